"""Designer labels in the stroke NLP: the terms that make a plan heed them, and refusing a label
the bundle has not learned.

A designer label (paper section 3.2) is an extra 0/1 column the designer added to the training
data, such as ``rough_surface``, learned by the bundle's designer net (``carve train --labels``).
A plan can avoid it (keep its logit at most ``-margin``) or want it (at least ``margin``),
through :class:`~planner.stroke.constraints.DesignerLabelMargin`, and penalise its probability
through :class:`~planner.stroke.costs.DesignerLabelPenalty`.
"""

from planner.errors import PlannerError
from planner.stroke.constraints import DesignerLabelMargin
from planner.stroke.costs import DesignerLabelPenalty

DESIGNER_TERMS = (DesignerLabelMargin, DesignerLabelPenalty)


def designer_label_terms(avoid=(), want=(), margin: float | None = 1.0, weight: float = 0.0) -> tuple:
    """The constraints and costs that make the learned planner heed designer labels.

    Parameters
    ----------
    avoid, want : sequence of str
        Labels a plan should keep off (e.g. ``rough_surface``) or on (e.g. ``crisp_edge``).
    margin : float or None
        The margin in logits of each label's :class:`DesignerLabelMargin`, >= 0; None for no
        margin constraint (then ``weight`` must be > 0).
    weight : float
        The weight of each label's :class:`DesignerLabelPenalty`, >= 0; 0 for none.

    Returns
    -------
    (constraints, costs) : two tuples, to add to the planner's defaults

    Raises
    ------
    PlannerError
        A label named twice, a negative margin or weight, or neither a margin nor a weight.

    Examples
    --------
    >>> constraints, costs = designer_label_terms(avoid=["rough_surface"], weight=0.5)
    >>> [c.name for c in constraints], [c.name for c in costs]
    (['designer_margin:rough_surface'], ['designer:rough_surface'])
    """
    labels = [(label, True) for label in avoid] + [(label, False) for label in want]
    names = [label for label, _ in labels]
    for label in names:
        if names.count(label) > 1:
            raise PlannerError(f"designer label {label!r} is named {names.count(label)} times; avoid or want each "
                               "label once")
    if margin is not None and not margin >= 0:
        raise PlannerError(f"the designer label margin is {margin!r}; it must be >= 0 logits")
    if not weight >= 0:
        raise PlannerError(f"the designer label weight is {weight!r}; it must be >= 0")
    if labels and margin is None and weight == 0:
        raise PlannerError("designer labels need a margin or a weight > 0 to have any effect")
    constraints = tuple(DesignerLabelMargin(label, margin, avoid=a) for label, a in labels) if margin is not None else ()
    costs = tuple(DesignerLabelPenalty(label, weight, avoid=a) for label, a in labels) if weight > 0 else ()
    return constraints, costs


def check_designer_label(label: str, learned) -> None:
    """Refuse a designer label the bundle has not learned, naming those it has."""
    if label not in learned:
        has = f"it has learned {', '.join(learned)}" if learned else "it has learned none"
        raise PlannerError(f"the model bundle has no designer label {label!r} ({has}); train one with "
                           f"`carve train --data FILE.csv --labels {label} --out DIR` on data holding a {label} column")


def check_designer_terms(bundle, terms) -> None:
    """Refuse, before any problem is built, terms on designer labels ``bundle`` has not learned."""
    for term in terms:
        if isinstance(term, DESIGNER_TERMS):
            check_designer_label(term.label, bundle.designer_labels)
