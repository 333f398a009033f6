"""The text of a checked program: its names, its layout, and how a long program is split.

Every name is made here from counters, never from plan text (a plan's cut id reaches a module
only through ``comment_text``, in a comment):

- ``PERS tooldata tGouge`` (``GougeTool.tooldata()``) and ``PERS wobjdata wBoard`` (``uframe`` the
  ``WorkObject``'s pose, ``oframe`` the identity);
- ``CONST speeddata vAir`` and one ``vFeed<mm/s>`` per distinct feed, rounded down to 0.1 mm/s (``vFeed12_5``:
  12.5 mm/s), with ABB's predefined ``v_ori``, ``v_leax`` and ``v_reax`` of 500 deg/s, 5000 mm/s
  and 1000 deg/s (those of ``v100 := [100, 500, 5000, 1000]``);
- ``CONST robtarget`` ``c0001_app``, ``c0001_000`` ... ``c0001_ret``: cut 1's approach, frames and
  retract, cuts numbered from 1 in plan order, extax ``9E9`` (no external axes); before a cut's
  approach, where the path from the last cut needs them, its via targets ``c0002_lift`` (over
  the last retract), ``c0002_via`` (where there is one) and ``c0002_over`` (over the approach);
- ``PROC Cut0001``: ``MoveJ`` to the approach (vAir, fine), ``MoveL`` down to the first frame (its
  feed, fine), along the frames (each move at its target frame's feed, the cut zone), the last
  frame ``fine``, ``MoveL`` up to the retract (fine), all with ``tGouge \\WObj:=wBoard``; a cut
  with via targets starts instead with ``MoveL`` up to the lift, ``MoveJ`` across to each of the
  others (vAir, the air zone) and ``MoveL`` down to the approach (vAir, fine);
- ``PROC main``: ``ConfJ \\On; ConfL \\On;`` and the calls.

The header comments say what wrote the program and, for a board of known thickness, name it in
one ``! Board: L x W mm, T mm thick, species; ...`` line, which ``carve check-rapid`` reads to hold
every target above the board's floor (``feeds.BOARD_COMMENT``).

A program of at most ``max_lines`` lines is one module, ``main`` calling the cuts. A longer one is
split: ``FILE.mod`` holds the data and ``main``, which calls ``Part2``, ``Part3``, ...; part k is
module ``NAME_k`` in ``FILE_k.mod``, with its cuts' robtargets, ``PROC Partk`` calling them, and
their PROCs, as many whole cuts as fit in ``max_lines``.
"""

import re

import numpy as np

from planner.errors import PlannerError
from planner.rapid.syntax import MAX_IDENTIFIER, comment_text, identifier, number
from targets.board import BOARD_FLOOR_MM

TOOL, WOBJ, AIR = "tGouge", "wBoard", "vAir"
_SPEED_TAIL = "500, 5000, 1000"
_EXTAX = "[9E9, 9E9, 9E9, 9E9, 9E9, 9E9]"
NEWLINE = "\n"   # every module line ends with one, so counting them counts lines


def speed_name(v_mm_s: float) -> str:
    """The speeddata of a feed, e.g. ``vFeed12_5`` for 12.5 mm/s."""
    tenths = int(round(v_mm_s * 10.0))
    return f"vFeed{tenths // 10}_{tenths % 10}"


def render_program(name: str, robot: str, cuts: tuple, tool, workobject, settings, board=None) -> tuple:
    """The text of each module of the program, part 1 first (see the module docstring)."""
    width = max(4, len(str(len(cuts))))
    frame_width = max(3, len(str(max(len(c.feed_mm_s) for c in cuts) - 3)))
    blocks = [_cut_block(k + 1, len(cuts), cut, width, frame_width, settings) for k, cut in enumerate(cuts)]
    feeds = sorted({float(v) for cut in cuts for v in cut.feed_mm_s[1:]})
    taken = {n.lower() for b in blocks for n in b["names"]} | {n.lower() for n in (TOOL, WOBJ, AIR, "main")}
    if name.lower() in taken | {speed_name(v).lower() for v in feeds} or re.fullmatch(r"part\d+", name.lower()):
        # Renamed, the module on the controller would not be the one the file names.
        raise PlannerError(f"the module name {name!r} is also the name of a routine or data of the program (RAPID "
                           "names share one namespace, modules included, in any case): give the program another "
                           "name (the file another stem)")
    speeds = [(AIR, settings.air_speed_mm_s)] + [(speed_name(v), v) for v in feeds]
    data = [_tooldata(tool), _wobjdata(workobject)] + [f"CONST speeddata {speed} := [{number(v, 1)}, {_SPEED_TAIL}];"
                                                       for speed, v in speeds]
    n_frames = sum(len(c.feed_mm_s) - 2 for c in cuts)
    comments = [f"Written by adaptive-carving (carve rapid) for an ABB {comment_text(robot)}: {len(cuts)} cuts, "
                f"{n_frames} frames.", "An offline program: check it in RobotStudio, then run it at reduced speed.",
                f"Speeds are the plan's feeds in mm/s; positions are mm in {WOBJ}, the board's top corner."]
    comments += _board_comment(board or {})
    single = _module(name, comments, data + [line for b in blocks for line in b["data"]],
                     [b["call"] for b in blocks], [b["proc"] for b in blocks])
    if single.count(NEWLINE) <= settings.max_lines:
        return (single,)
    parts = _pack(name, blocks, settings.max_lines)
    main = _module(name, comments + [f"Split into {len(parts) + 1} modules of at most {settings.max_lines} lines: "
                                     f"this one, then {name}_2 to {name}_{len(parts) + 1}."],
                   data, [f"Part{k + 2}" for k in range(len(parts))], [])
    if main.count(NEWLINE) > settings.max_lines:
        raise PlannerError(f"the main module would be {main.count(NEWLINE)} lines, over the {settings.max_lines}-line "
                           "module limit; raise the limit")
    return (main,) + tuple(parts)


def _cut_block(k: int, n_cuts: int, cut, width: int, frame_width: int, settings) -> dict:
    n = len(cut.feed_mm_s) - 2
    air = [f"c{k:0{width}d}_{via.role}" for via in cut.entry]
    names = (air + [f"c{k:0{width}d}_app"] + [f"c{k:0{width}d}_{f:0{frame_width}d}" for f in range(n)]
             + [f"c{k:0{width}d}_ret"])
    targets = [(via.trans_mm, via.rot_wxyz, via.robconf) for via in cut.entry] + list(
        zip(cut.trans_mm, cut.rot_wxyz, cut.robconf))
    data = [f"CONST robtarget {target} := [[{', '.join(number(v, 3) for v in trans)}], "
            f"[{', '.join(number(q, 8) for q in rot)}], [{', '.join(map(str, conf))}], {_EXTAX}];"
            for target, (trans, rot, conf) in zip(names, targets)]
    zones = ([settings.air_zone] * len(air) + ["fine", "fine"] + [settings.cut_zone] * (n - 2)
             + ["fine"] * (1 if n > 1 else 0) + ["fine"])
    speeds = [AIR] * (len(air) + 1) + [speed_name(v) for v in cut.feed_mm_s[1:]]
    instructions = ([via.instruction for via in cut.entry] + ["MoveL" if cut.entry else "MoveJ"]
                    + ["MoveL"] * (n + 1))
    moves = [f"    {instruction} {target}, {speed}, {zone}, {TOOL} \\WObj:={WOBJ};"
             for instruction, target, speed, zone in zip(instructions, names, speeds, zones)]
    proc = f"Cut{k:0{width}d}"
    header = [f"  PROC {proc}()", f"    ! Cut {k} of {n_cuts}: plan cut {comment_text(cut.cut_id)}, pass "
                                  f"{int(cut.pass_index)}, {n} frames."]
    return {"data": data, "call": proc, "proc": header + moves + ["  ENDPROC"], "names": names + [proc]}


def _pack(name: str, blocks: list, max_lines: int) -> list:
    """Whole cuts into part modules of at most ``max_lines`` lines each, in order."""
    cost = lambda block: len(block["data"]) + len(block["proc"]) + 2   # + its call and a blank line
    overhead = _part(name, 2, blocks[:1]).count(NEWLINE) - cost(blocks[0])
    groups, lines = [[]], overhead
    for block in blocks:
        if overhead + cost(block) > max_lines:
            raise PlannerError(f"a cut's RAPID alone is {overhead + cost(block)} lines, over the {max_lines}-line "
                               f"module limit ({block['proc'][1].strip()}); raise the limit")
        if groups[-1] and lines + cost(block) > max_lines:
            groups.append([])
            lines = overhead
        groups[-1].append(block)
        lines += cost(block)
    return [_part(name, k + 2, group) for k, group in enumerate(groups)]


def _part(name: str, k: int, blocks: list) -> str:
    calls = [f"    {b['call']};" for b in blocks]
    first, last = blocks[0]["call"], blocks[-1]["call"]
    return _module(identifier(f"{name[:MAX_IDENTIFIER - len(str(k)) - 1]}_{k}"),
                   [f"Part {k} of program {name}: {first} to {last}, called by main in module {name}."],
                   [line for b in blocks for line in b["data"]], None,
                   [[f"  PROC Part{k}()"] + calls + ["  ENDPROC"]] + [b["proc"] for b in blocks])


def _module(name: str, comments: list, data: list, main_calls, routines: list) -> str:
    lines = [f"MODULE {name}"] + [f"  ! {c}" for c in comments] + [f"  {d}" for d in data] + [""]
    if main_calls is not None:
        lines += ["  PROC main()", "    ConfJ \\On;", "    ConfL \\On;"] + [f"    {c};" for c in main_calls]
        lines += ["  ENDPROC", ""]
    for routine in routines:
        lines += routine + [""]
    return "\n".join(lines[:-1] + ["ENDMODULE", ""])


def _tooldata(tool) -> str:
    fields = tool.tooldata()
    nums = lambda values, decimals: ", ".join(number(v, decimals) for v in values)
    return (f"PERS tooldata {TOOL} := [{'TRUE' if fields['robhold'] else 'FALSE'}, [[{nums(fields['trans_mm'], 3)}], "
            f"[{nums(fields['rot_wxyz'], 8)}]], [{number(fields['mass_kg'], 3)}, [{nums(fields['cog_mm'], 3)}], "
            f"[{nums(fields['aom_wxyz'], 8)}], {nums(fields['inertia_kgm2'], 6)}]];")


def _board_comment(board: dict) -> list:
    """The board in one header line, for the operator and for ``carve check-rapid`` (``feeds.BOARD_COMMENT``),
    which holds every target above its floor; none for a board of unknown thickness."""
    if "thickness_mm" not in board:
        return []
    thickness = float(board["thickness_mm"])
    size = " x ".join(number(float(board[k]), 3) for k in ("length_mm", "width_mm") if k in board)
    species = f", {comment_text(board['species'])}" if "species" in board else ""
    return [f"Board: {size + ' mm, ' if size else ''}{number(thickness, 3)} mm thick{species}; no target is lower "
            f"than z {number(-(thickness - BOARD_FLOOR_MM), 3)} mm in {WOBJ}."]


def _wobjdata(workobject) -> str:
    origin = ", ".join(number(v, 3) for v in workobject.origin_mm)
    rotation = ", ".join(number(q, 8) for q in np.asarray(workobject.quaternion_wxyz))
    return f'PERS wobjdata {WOBJ} := [FALSE, TRUE, "", [[{origin}], [{rotation}]], [[0, 0, 0], [1, 0, 0, 0]]];'
