"""Following a read-back program's calls from ``main``: the moves in the order it runs them, bounded.

The checker follows the calls on a stack of its own, not by recursion, and stops where a module of
a few lines would make it run for ever: a routine that calls itself, calls nested deeper than
MAX_CALL_DEPTH, more than MAX_RUN_MOVES moves, or more than MAX_RUN_CALLS calls (routines calling
each other that move nothing still multiply: twelve that each call the next ten times make 10^11
calls from a 3 kB module). The moves and calls each routine makes in turn are counted from its
statements first, so a program past either limit is refused before one move is followed (a main
calling a cut 200,000 times was followed for its first million moves).
"""

from planner.rapid.reach import Move

MAX_CALL_DEPTH = 64
"""Calls deeper than this are refused: the checker follows them on a stack of its own, and no plan's
program nests more than a few (main, a part, a stroke)."""
MAX_RUN_MOVES = 1_000_000
"""Moves followed through the calls: a few procedures calling each other twice over would run
billions, from a module of a few lines. Past it, no move is checked (a plan's program runs one
move per frame and a few per cut: a million is a plan near the plan file's size limit)."""
MAX_RUN_CALLS = MAX_RUN_MOVES // 2
"""Calls followed from ``main``. A program carve rapid writes calls each cut once (from main or its
part) and each part once (from main), and a part holds at least one cut: at most two calls per cut.
Each cut runs at least four moves (its approach, the contract's two frames at least,
``plan_checks.MIN_CUT_FRAMES``, and its retract), so a program within MAX_RUN_MOVES makes at most
MAX_RUN_MOVES / 2 calls; past that, calls that move nothing are multiplying."""
_END = object()


def _too_many_moves() -> tuple:
    return ("structure", f"main runs more than {MAX_RUN_MOVES} moves through its calls; the checker follows at most "
                         "that many, and checks none")


def run_moves(routines: dict, steps: dict, main_module) -> tuple:
    """``(moves, problems)``: the moves in the order ``main`` runs them, and ``("structure", message)``
    for each routine that calls one already running (once per caller and callee), and for calls deeper
    than MAX_CALL_DEPTH, more than MAX_RUN_MOVES moves or more than MAX_RUN_CALLS calls (where the run
    stops).

    ``routines`` is ``{lower-case name: reader.Routine}``, ``steps`` each routine's statements as a
    ``reach.Move``, a lower-case routine name (a call) or None (neither). A call is refused as soon as
    the calls its routine makes in turn (``_calls_within``) would take main past MAX_RUN_CALLS, or the
    moves it runs past MAX_RUN_MOVES, so a module of a few lines that would make billions of calls, or a
    main calling a cut 200,000 times, is refused without following them.
    """
    if "main" not in routines:
        return [], [("structure", f"{main_module.path.name} has no PROC main")]
    within, moves_within = _calls_within(steps)
    moves, problems, n_calls, recursions = [], [], 0, set()
    calls = [("main", iter(steps["main"]))]
    while calls:
        key, remaining = calls[-1]
        step = next(remaining, _END)
        if step is _END:
            calls.pop()
        elif isinstance(step, Move):
            moves.append(step)
            if len(moves) > MAX_RUN_MOVES:
                return [], problems + [_too_many_moves()]
        elif any(step == running for running, _ in calls):
            if (key, step) not in recursions:
                recursions.add((key, step))
                problems.append(("structure", f"PROC {routines[key].name} calls {routines[step].name}, which is "
                                              "already running: the program would never end"))
        elif step is not None:
            caller, callee = routines[key].name, routines[step].name
            if len(calls) > MAX_CALL_DEPTH:   # the new call would be len(calls) deep
                return moves, problems + [("structure", f"PROC {caller} calls {callee} {len(calls)} calls deep from "
                                                        f"main; the checker follows at most {MAX_CALL_DEPTH}")]
            n_calls += 1
            ahead = within.get(step) or 0   # None where it reaches a recursion: then the calls are counted as made
            if n_calls + ahead > MAX_RUN_CALLS:
                made = f"{ahead}" if ahead <= MAX_RUN_CALLS else f"more than {MAX_RUN_CALLS}"
                return [], problems + [("structure", f"PROC {caller} calls {callee}, call {n_calls} from main"
                                                     + (f", and {callee} makes {made} calls in turn" if ahead else "")
                                                     + f"; the checker follows at most {MAX_RUN_CALLS} calls from "
                                                       "main, and checks no move")]
            if len(moves) + (moves_within.get(step) or 0) > MAX_RUN_MOVES:   # refused before they are followed
                return [], problems + [_too_many_moves()]
            calls.append((step, iter(steps[step])))
    return moves, problems


def _calls_within(steps: dict) -> tuple:
    """``({routine: calls it makes in turn, all told}, {routine: moves it runs, its calls' included})``, each
    at most its limit + 1, for each routine that reaches no recursion; None for one that does (what it makes
    then depends on who called it).

    A depth-first walk by hand (a module may chain more routines than Python recurses): a routine
    calling one still being walked (itself included) closes a recursion, and so reaches one, as does
    every routine calling a routine that reaches one.
    """
    within, moves_within, walking = {}, {}, set()
    for root in steps:
        if root in within:
            continue
        stack = [(root, iter(steps[root]))]
        walking.add(root)
        while stack:
            key, remaining = stack[-1]
            step = next((s for s in remaining if isinstance(s, str) and s not in within and s not in walking), _END)
            if step is _END:
                stack.pop()
                walking.discard(key)
                made = [(within.get(s), moves_within.get(s)) for s in steps[key] if isinstance(s, str)]
                if any(calls is None for calls, _ in made):   # still walking, or recursive
                    within[key] = moves_within[key] = None
                    continue
                within[key] = min(sum(1 + calls for calls, _ in made), MAX_RUN_CALLS + 1)
                moves_within[key] = min(sum(isinstance(s, Move) for s in steps[key]) + sum(m for _, m in made),
                                        MAX_RUN_MOVES + 1)
            else:
                walking.add(step)
                stack.append((step, iter(steps[step])))
    return within, moves_within
