"""Training a model bundle: cross-validate each net the paper's way, then fit its ensemble.

The bundle holds three nets, each an ensemble of a few members fitted from different seeds:
the planning forward net (commands to depth, width, length and force), the classifier (one
logit each for tool damage, material removal and success) and the inverse net (a carved
geometry to the commands that made it). Cross-validation scores one member per fold. A
designer who has labelled frames of their own (extra 0/1 columns such as ``rough_surface``)
adds a fourth, the designer net (:func:`designer_recipe`), scored the same way.
"""

import hashlib
import math
from dataclasses import dataclass, field
from importlib import metadata

import numpy as np

from nets.bundle import ModelBundle, TrainedNet
from nets.crossval import checked_folds, constant_labels, cross_validate, some, too_few_cuts
from nets.dataset import CutDataset, check_folds
from nets.dataset_rules import CONTRACT_COLUMNS
from nets.domain import DomainOfValidity
from nets.errors import NetsError
from nets.estimators import EnsembleClassifier, EnsembleRegressor, SmoothMLPClassifier, SmoothMLPRegressor
from nets.features import CLASSIFIER, DESIGNER, FORWARD_PLANNING, INVERSE, FeatureSet, designer_features


@dataclass(frozen=True)
class NetRecipe:
    """How one net of a bundle is built: its features, its kind, its size and training."""

    name: str
    features: FeatureSet
    classifier: bool
    hidden: tuple = (32, 32)
    alpha: float = 1e-4
    max_iter: int = 400
    members: int = 3

    def estimator(self, seed: int = 0):
        kind = SmoothMLPClassifier if self.classifier else SmoothMLPRegressor
        return kind(hidden_layer_sizes=self.hidden, alpha=self.alpha, max_iter=self.max_iter, random_state=seed)

    def ensemble(self, seed: int = 0):
        kind = EnsembleClassifier if self.classifier else EnsembleRegressor
        return kind(self.estimator(seed), n_members=self.members, random_state=seed)


BUNDLE_RECIPES = (
    # The planner evaluates forward and classifier nets, and their second derivatives, at every
    # IPOPT iteration: 16 units a layer cost a third of 32 at the same MAE and accuracy (within
    # 0.01 mm and 1 point on the default data), and a stronger L2 penalty gives the classifier
    # smooth logits (a slope of about 1 per degree of tool angle instead of 30) that IPOPT can
    # follow to a margin; it also cross-validates better. See BENCHMARKS.md.
    NetRecipe("forward", FORWARD_PLANNING, classifier=False, hidden=(16, 16), alpha=1e-2),
    NetRecipe("classifier", CLASSIFIER, classifier=True, hidden=(16, 16), alpha=1.0),
    NetRecipe("inverse", INVERSE, classifier=False),
)


def designer_recipe(labels, hidden: tuple = (16, 16), alpha: float = 1.0, max_iter: int = 400,
                    members: int = 3) -> NetRecipe:
    """The recipe of the designer net: one logit per designer label, from the commands.

    Its defaults are the classifier's, for the same reason: the planner follows its logits to a
    margin inside the NLP, which needs them smooth.

    Parameters
    ----------
    labels : sequence of str
        Extra 0/1 columns of the training data (see :func:`nets.features.designer_features`).

    Examples
    --------
    >>> recipes = BUNDLE_RECIPES + (designer_recipe(["rough_surface"]),)
    >>> [r.name for r in recipes], recipes[-1].features.outputs
    (['forward', 'classifier', 'inverse', 'designer'], ('rough_surface',))
    """
    return NetRecipe(DESIGNER, designer_features(labels), classifier=True, hidden=hidden, alpha=alpha,
                     max_iter=max_iter, members=members)


@dataclass(frozen=True)
class TrainingReport:
    """What :func:`train_bundle` measured and built."""

    bundle: ModelBundle
    scores: dict = field(default_factory=dict)   # net name -> FoldScores


def train_bundle(dataset: CutDataset, recipes=BUNDLE_RECIPES, n_folds: int = 5, seed: int = 0,
                 progress: bool = True, files=(), checkpoints=None) -> TrainingReport:
    """Cross-validate and fit every net of ``recipes`` on ``dataset``.

    Parameters
    ----------
    dataset : CutDataset
        All training data (several sessions may be concatenated).
    recipes : sequence of NetRecipe
        :data:`BUNDLE_RECIPES` by default; add :func:`designer_recipe` to learn designer labels.
    n_folds : int
        Folds of the grouped cross-validation (the paper uses 5).
    seed : int
        Seeds the folds and the networks.
    progress : bool
        Progress bars over folds and nets.
    files : sequence of (name, sha256)
        The source files, recorded in the manifest.
    checkpoints : nets.checkpoints.TrainingCheckpoints, optional
        Where every fold and net is kept as it finishes, and read back from, so that a training
        interrupted and run again fits only what it had not finished, into the same bundle.

    Raises
    ------
    NetsError
        What :func:`check_training_data` refuses, before anything is fitted. On a refusal the entries
        this training kept or read in ``checkpoints`` are discarded: a rerun is refused the same way.
    """
    scores, nets = {}, {}
    try:
        check_training_data(dataset, recipes, n_folds, seed)
        # The domain is where whole grooves were learned (clean cuts), not where only a depth or a force
        # was: completed cuts include a session's exploring cuts at 1-10 deg that carve nothing, and a
        # cut drawn there is no cut at all. Made first: it takes no fitting, and a refusal from it must
        # not come after every net is fitted.
        forward_rows = FORWARD_PLANNING.select(dataset, outputs=("length_mm",))
        domain = DomainOfValidity.from_inputs(FORWARD_PLANNING.matrices(forward_rows)[0], FORWARD_PLANNING.inputs,
                                              seed=seed)
        for recipe in recipes:
            kept = checkpoints.for_net(recipe, dataset, n_folds, seed) if checkpoints is not None else None
            scores[recipe.name] = cross_validate(recipe.estimator(seed), recipe.features, dataset, n_folds, seed,
                                                 progress, kept=kept)
            nets[recipe.name] = kept.load_net() if kept is not None else None
            if nets[recipe.name] is None:
                X, Y = recipe.features.matrices(recipe.features.select(dataset))
                nets[recipe.name] = TrainedNet.from_ensemble(recipe.name, recipe.features,
                                                             recipe.ensemble(seed).fit(X, Y))
                if kept is not None:
                    kept.save_net(nets[recipe.name])
    except NetsError:
        # A refusal of these data and settings: run again, it is refused again, so what it kept would
        # never be read back (an interrupt, which is no NetsError, keeps them to resume).
        if checkpoints is not None:
            checkpoints.discard()
        raise
    bundle = ModelBundle(nets, domain, contract_cv(scores, n_folds), cv_details(scores),
                         training_data_record(dataset, files), library_versions())
    return TrainingReport(bundle, scores)


def check_training_data(dataset: CutDataset, recipes=BUNDLE_RECIPES, n_folds: int = 5, seed: int = 0) -> None:
    """Refuse, before anything is fitted, data that :func:`train_bundle` could not train or score.

    Refused: cuts that repeat another cut frame for frame (:func:`repeated_cuts`); a designer label
    that is not 0/1, or that takes one value on every frame the designer net learns from; and
    ``n_folds`` where some net's cross-validation would hold a test fold without one of the cuts an
    output learns from (checked against every selection of every net, and the folds it makes).

    A designer label that never varies is refused where a built-in one is trained with a warning
    (:func:`constant_label_warnings`): the designer net is trained for the labels it is asked for
    alone, and one that is always 0 would let every plan's ``--avoid-label`` hold without steering
    it, and no ``--want-label`` ever be met (always 1: the reverse).

    Raises
    ------
    NetsError
        Naming the cuts, the label or the net and the cuts it learns from, and the count.
    """
    check_folds(dataset, n_folds)
    repeats = repeated_cuts(dataset)
    if repeats:
        first, copies = repeats[0]
        more = sum(len(others) for _, others in repeats[1:])
        raise NetsError(f"cut{'s' if len(copies) > 1 else ''} {some(copies)} of {dataset.source} "
                        f"repeat{'' if len(copies) > 1 else 's'} cut {first} frame for frame (the same commands "
                        "and outcomes)" + (f", and {more} more repeat other cuts" if more else "")
                        + "; cross-validation would test the nets on copies of cuts they were trained on, and "
                        "overstate them: keep one cut of each")
    for recipe in recipes:
        for label in recipe.features.designer_labels:   # not 0/1: refused by its row in the data given
            dataset.label(label)
        if recipe.features.designer_labels:
            rows = recipe.features.select(dataset)
            constant = constant_labels(recipe.features, recipe.features.matrices(rows)[1])
            if constant:
                label, value = next(iter(constant.items()))
                raise NetsError(f"designer label {label} is {value} on every frame the {recipe.name} net learns "
                                f"from (the {len(rows)} frames of the {rows.n_cuts} completed cuts of "
                                f"{dataset.source}): a net trained on it could only say {value}, which steers no "
                                "plan; label the cuts that show it and those that do not, or leave it out of the "
                                "labels")
    refusals = [refusal for recipe in recipes
                if (refusal := too_few_cuts(recipe.features, dataset, n_folds)) is not None]
    if refusals:   # the selection with the fewest cuts: its count is the most folds any net takes
        raise NetsError(min(refusals)[1])
    for recipe in recipes:
        checked_folds(recipe.features, dataset, n_folds, seed)


def repeated_cuts(dataset: CutDataset) -> list:
    """Cuts that repeat an earlier one frame for frame: ``[(first cut_id, (its repeats' cut_ids))]``.

    Compared on every number column of contract 1 (commands, outcomes and labels; not the cut's id or
    session, nor extra columns), bit for bit, frames in order. Two cuts recorded or simulated apart
    never agree to the last bit; a copy does.
    """
    columns = [name for name in CONTRACT_COLUMNS if name not in ("cut_id", "session")]
    order = np.lexsort((np.asarray(dataset["frame"]), dataset.cut_index))
    values = np.column_stack([np.asarray(dataset[name], float) for name in columns])[order]
    ends = np.cumsum(np.bincount(dataset.cut_index, minlength=dataset.n_cuts))
    first_of, repeats = {}, {}
    for k, (start, end) in enumerate(zip(np.concatenate(([0], ends[:-1])), ends)):
        first = first_of.setdefault(values[start:end].tobytes(), k)
        if first != k:
            repeats.setdefault(first, []).append(dataset.cut_ids[k])
    return [(dataset.cut_ids[first], tuple(copies)) for first, copies in repeats.items()]


def contract_cv(scores: dict, n_folds: int) -> dict:
    """The ``"cv"`` block of contract 4, as DESIGN.md shows it; designer labels join the
    built-in ones under ``"classification"``."""
    pick = lambda net, names: {n: v for n, v in scores[net].as_contract().items() if n in names} if net in scores else {}
    designer = scores[DESIGNER].outputs if DESIGNER in scores else ()
    return {"folds": n_folds,
            "regression": pick("forward", ("depth_mm", "width_mm", "length_mm")),
            "classification": pick("classifier", ("tool_damaging", "material_removal", "success"))
                              | pick(DESIGNER, designer),
            "inverse": pick("inverse", ("tool_angle_deg", "target_length_mm"))}


def cv_details(scores: dict) -> dict:
    """Every output of every net, with rows and cuts, and the success confusion matrices."""
    details = {}
    for name, s in scores.items():
        entry = {"outputs": s.as_contract(), "rows": s.n_rows, "cuts": s.n_cuts}
        if s.success_confusion is not None:
            entry["success_confusion"] = s.success_confusion.tolist()
        if s.combined_success_confusion is not None:
            entry["combined_success_confusion"] = s.combined_success_confusion.tolist()
        details[name] = entry
    return details


def dataset_sha256(dataset: CutDataset) -> str:
    """SHA-256 of a dataset's content (columns in order, values as stored), whatever its file layout."""
    digest = hashlib.sha256()
    for name in dataset.column_names:
        column = dataset[name]
        digest.update(name.encode())
        if column.dtype == object:
            digest.update("\x1f".join(map(str, column)).encode())
        else:
            digest.update(np.ascontiguousarray(column).tobytes())
    return digest.hexdigest()


def training_data_record(dataset: CutDataset, files=()) -> dict:
    """What the manifest says of the training data: its hash, its size, its sessions and their
    median tool angle and feed (a baseline planner works at a session's medians), and each number
    column's mean and standard deviation.

    The hash is of the values' bytes, so data generated again by the workshop on another CPU may
    not match it: numpy's vectorised sin, exp and log round the last bit differently from one
    instruction set to another (measured: the default data hashes differently on an AMD EPYC than
    on the machine that trained the shipped bundle, with every session median equal to 16 digits).
    The column summary compares such data within rounding (``same_training_data``)."""
    medians = {}
    for session in dataset.sessions:
        rows = dataset["session"] == session
        medians[session] = {name: float(np.median(dataset[name][rows])) for name in ("tool_angle_deg", "feed_mm_s")}
    return {"sha256": dataset_sha256(dataset), "rows": len(dataset), "cuts": dataset.n_cuts,
            "sessions": list(dataset.sessions), "session_medians": medians, "columns": column_summary(dataset),
            "files": [{"name": n, "sha256": h} for n, h in files]}


def column_summary(dataset: CutDataset) -> dict:
    """``{column: [mean, standard deviation]}`` of every number column."""
    return {name: [float(np.mean(dataset[name])), float(np.std(dataset[name]))] for name in dataset.column_names
            if dataset[name].dtype != object}


SAME_DATA_RELATIVE = 1e-9
"""How closely two records' figures must agree to be the same data: float rounding moves a mean of 9600
rows by about 1e-15 of itself; a changed recording or generator moves it by far more."""


def same_training_data(record: dict, other: dict) -> list:
    """What differs between two ``training_data_record``s beyond float rounding: a list of lines, empty when
    they describe the same data (the same hash, or the same sizes, sessions, medians and column summary)."""
    if record.get("sha256") == other.get("sha256"):
        return []
    differences = [f"{key}: {record.get(key)!r} against {other.get(key)!r}" for key in ("rows", "cuts", "sessions")
                   if record.get(key) != other.get(key)]
    if "columns" not in record or "columns" not in other:
        return differences + ["the hashes differ and a record has no column summary to compare within rounding"]
    if set(record["columns"]) != set(other["columns"]):
        return differences + [f"columns: {sorted(record['columns'])} against {sorted(other['columns'])}"]
    figures = [(f"{session} median {name}", value, other["session_medians"].get(session, {}).get(name))
               for session, medians in record["session_medians"].items() for name, value in medians.items()]
    figures += [(f"{name} {which}", value, other["columns"][name][k]) for name, values in record["columns"].items()
                for k, (which, value) in enumerate(zip(("mean", "sd"), values))]
    for label, value, against in figures:
        if against is None or not math.isclose(value, against, rel_tol=SAME_DATA_RELATIVE, abs_tol=1e-12):
            differences.append(f"{label}: {value!r} against {against!r}")
    return differences


def library_versions() -> dict:
    versions = {}
    for name in ("adaptive-carving", "torch", "numpy", "scikit-learn", "casadi"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def format_scores(scores: dict) -> str:
    """The cross-validation table as ``carve train`` prints it, with a warning under it for each label
    that never varies (:func:`constant_label_warnings`): its accuracy is not shown."""
    lines = [f"{'net':<11} {'output':<18} {'metric':<9} {'mean':>9} {'sd':>8}  {'rows':>6} {'cuts':>5}"]
    for name, s in scores.items():
        metric = "MAE" if s.kind == "regression" else "accuracy"
        for k, (output, mean, sd) in enumerate(zip(s.outputs, s.mean, s.sd)):
            if s.kind == "regression":
                value = f"{mean:>9.3f} {sd:>8.3f}"
            elif output in s.constant:
                value = f"{f'n/a: always {s.constant[output]}':>18}"
            else:
                value = f"{100 * mean:>8.1f}% {100 * sd:>7.1f}%"
            counts = f"{s.n_rows:>6} {s.n_cuts:>5}" if k == 0 else ""
            lines.append(f"{name if k == 0 else '':<11} {output:<18} {metric:<9} {value}  {counts}")
        if s.success_confusion is not None:
            c = s.success_confusion
            lines.append(f"{'':<11} success confusion (rows true, normalised): not successful "
                         f"[{c[0, 0]:.2f} {c[0, 1]:.2f}]  successful [{c[1, 0]:.2f} {c[1, 1]:.2f}]")
    return "\n".join(lines + [f"warning: {text}" for text in constant_label_warnings(scores)])


def constant_label_warnings(scores: dict) -> list:
    """One line for each label a classifier was cross-validated on that has one value on every frame it
    learns from.

    Such a label teaches nothing: the net can only say that value, and scores 100 % on folds that
    hold nothing else. It is trained all the same, not refused: a session rarely shows every event
    (a carver's 12 cuts that never stall the tool), and its other nets and labels are worth having.
    """
    return [f"{output} is {value} on every frame of the {s.n_cuts} cuts the {name} net learns from: it can "
            f"only say {value}; its accuracy is not informative" for name, s in scores.items()
            for output, value in s.constant.items()]
