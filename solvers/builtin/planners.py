"""OMPL's asymptotically optimal planners on the free formulation: one adapter, a few lines per planner.

The planner searches the map's plane (a 2-D RealVectorStateSpace). Its state validity, motion validity and
motion cost all go through the harness's counted segment objective (bench/cell/segments.py), its termination
condition is that objective's budget, and its best solution cost is noted for the anytime trace at each check
of that condition. The heuristics (distance over the map's speed bound) read no terrain. PRM*'s roadmap is
grown from this thread and searched here (_roadmap: its own solve hangs). Not offered: FMT* (OMPL 2.0.1's FMT
crashes when freed after a run whose frontier emptied, which a budget that refuses segments mid-expansion causes:
a segmentation fault at budgets of 10-150 on the conformance problem).
"""
import heapq
import math
from importlib.metadata import PackageNotFoundError, version

from roverbench.solvers import BudgetExhausted, Plugin, SolverError, SolverResult

STALL_CHECKS = 20_000       # termination checks in a row without a new segment read that end a run


def _ompl():
    """OMPL's base, geometric and util modules, or one line naming the extra that installs them."""
    try:
        from ompl import base, geometric, util
    except ImportError:
        raise ImportError("the planners need ompl: pip install 'roverbench[planners]'") from None
    return base, geometric, util


def _space_information(ob, objective):
    """(The map's plane with the harness's state and motion validity, the motion validator: kept alive by the
    caller while the planner runs)."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for axis, (low, high) in enumerate(zip(*objective.map_bounds)):
        bounds.setLow(axis, low)
        bounds.setHigh(axis, high)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: objective.state_valid(s[0], s[1]))

    class Motion(ob.MotionValidator):
        def checkMotion(self, a, b, *last_valid):
            return objective.segment(a[0], a[1], b[0], b[1])[1]

    motion = Motion(si)
    si.setMotionValidator(motion)
    si.setup()
    return si, motion


def _time_objective(ob, si, objective):
    """The mission time as OMPL's optimization objective: segment times, and distance over the speed bound as
    the admissible heuristics the informed planners prune with."""
    goal = objective.goal_xy

    class Time(ob.OptimizationObjective):
        def motionCost(self, a, b):
            return ob.Cost(objective.segment(a[0], a[1], b[0], b[1])[0])

        def motionCostHeuristic(self, a, b):
            return ob.Cost(math.hypot(b[0] - a[0], b[1] - a[1]) / objective.speed_bound)

        def costToGo(self, state, _goal):
            return ob.Cost(math.hypot(goal[0] - state[0], goal[1] - state[1]) / objective.speed_bound)

        def hasCostToGoHeuristic(self):
            return True

        def isSymmetric(self):
            return objective.symmetric

    return Time(si)


def _without_pruning(planner):
    """BIT* without pruning. Its pruning removes the samples that can no longer improve the path from its
    nearest-neighbour structure (a GNAT, which rebuilds itself as removals pile up) inside one iteration, where no
    termination condition is checked: on the steep slope-limited crater map such iterations grew with the samples
    to 44 s at 33 000 (a 15-minute one was seen at budget 3000), none passed 0.19 s without pruning, and the costs
    matched (bench/MEASUREMENTS.md, "Planners against the optimizers"). A pruned sample could not have improved the
    path, as BIT* queues no edge its heuristics rule out: pruning saves memory, not charged evaluations."""
    planner.setPruning(False)


def _solve(planner_class, objective, options, seed, configure=None, search=None):
    """One run of OMPL's `planner_class` on the counted segments: its path as a polyline, or the harness's stop."""
    ob, og, ou = _ompl()
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed + 1)        # OMPL ignores a seed of 0
    si, _motion = _space_information(ob, objective)
    cost = _time_objective(ob, si, objective)
    problem = ob.ProblemDefinition(si)
    start, goal = si.allocState(), si.allocState()
    (start[0], start[1]), (goal[0], goal[1]) = objective.start_xy, objective.goal_xy
    problem.setStartAndGoalStates(start, goal, 1e-9)
    problem.setOptimizationObjective(cost)
    planner = getattr(og, planner_class)(si)
    if configure is not None:
        configure(planner)
    try:
        outcome = _plan(ob, planner, problem, cost, objective, search or _searched)
    finally:
        del planner         # a planner frees its states through the space: it must go before the space does
    vertices, value, exact, status = outcome
    if vertices is None:
        if objective.spent:
            raise BudgetExhausted(f"{planner_class} found no path within the budget ({status})")
        raise SolverError(f"{planner_class} found no path ({status})")
    return SolverResult(vertices, value, exact and not objective.spent, status, None)


def _plan(ob, planner, problem, cost, objective, search):
    """Set the planner up and run `search` until its own end or the budget: (vertices or None, their cost, exact,
    status)."""
    planner.setProblemDefinition(problem)
    planner.setup()
    return search(ob, planner, problem, cost, objective, _termination(objective, getattr(planner, "bestCost", None)))


def _searched(ob, planner, problem, cost, objective, done):
    """The planner's own solve until `done`, and the path it found."""
    status = str(planner.solve(ob.PlannerTerminationCondition(done)))
    if not problem.hasSolution():
        return None, None, False, status
    path = problem.getSolutionPath()
    return ([(s[0], s[1]) for s in path.getStates()], path.cost(cost).value(), problem.hasExactSolution(), status)


def _termination(objective, best):
    """The planner's termination condition, noting its best cost (if it has one) for the trace at each check."""
    bound = math.dist(objective.start_xy, objective.goal_xy) / objective.speed_bound
    idle = {"checks": 0, "charged": objective.charged}

    def done():
        """The budget spent, the best cost at the admissible bound to 1e-9 (no path is faster), or STALL_CHECKS
        checks in a row without a new segment read (a planner that prunes every sample can loop without spending)."""
        if best is not None:
            so_far = best().value()
            objective.note_best(so_far)
            if so_far <= bound * (1.0 + 1e-9):
                return True
        fresh = objective.charged > idle["charged"]
        idle["checks"], idle["charged"] = 0 if fresh else idle["checks"] + 1, objective.charged
        return objective.spent or idle["checks"] >= STALL_CHECKS

    return done


def _roadmap(ob, planner, _problem, _cost, objective, done):
    """PRM*'s run. Its own solve searches the roadmap in a second thread whose Python callbacks (the heuristic, a
    Python termination condition) wait for the interpreter lock this thread holds while it waits for that one: a
    hang. So its solve runs once under OMPL's C++ always-true condition (it adds the start and the goal as
    milestones and searches nothing), the roadmap grows from this thread until `done`, and the cheapest start-goal
    path over it is found here by the segment times PRM* read (Dijkstra; the roadmap is undirected, as PRM*'s own
    search takes it: an edge costs the time of the direction it was read in, and the harness reads the path)."""
    planner.solve(ob.plannerAlwaysTerminatingCondition())
    planner.growRoadmapPtc(ob.PlannerTerminationCondition(done))
    data = ob.PlannerData(planner.getSpaceInformation())
    planner.getPlannerData(data)
    xy = [(data.getVertex(i).getState()[0], data.getVertex(i).getState()[1]) for i in range(data.numVertices())]
    start, goal = data.getStartIndex(0), data.getGoalIndex(0)
    cost, previous, queue = {start: 0.0}, {}, [(0.0, start)]
    while queue:
        so_far, i = heapq.heappop(queue)
        if i == goal:
            break
        if so_far > cost[i]:
            continue
        for j in data.getEdges(i):
            read = objective.known(*xy[i], *xy[j]) or objective.known(*xy[j], *xy[i])
            if read is not None and read[1] and so_far + read[0] < cost.get(j, math.inf):
                cost[j], previous[j] = so_far + read[0], i
                heapq.heappush(queue, (cost[j], j))
    if goal not in cost:
        return None, None, False, "no roadmap path from the start to the goal"
    path = [goal]
    while path[-1] != start:
        path.append(previous[path[-1]])
    return [xy[i] for i in reversed(path)], cost[goal], True, "Exact solution"


def _ompl_version():
    """The installed OMPL's version, for the plugins' versions (read from its metadata: nothing is imported)."""
    try:
        return version("ompl")
    except PackageNotFoundError:
        return "missing"


def _planner(name, planner_class, doc, configure=None, search=None):
    """A planner plugin on the shared adapter (`configure`: its settings, given the new planner; `search`: how it
    runs, its own solve by default)."""
    def solve(objective, options, seed):
        return _solve(planner_class, objective, options, seed, configure, search)

    return Plugin(name, "planners", solve, uses_gradient=False, handles_bounds=True, handles_constraints=True,
                  stochastic=True, formulation="free", version=f"2/ompl-{_ompl_version()}", doc=doc)


PLUGINS = [
    _planner("rrtstar", "RRTstar", "OMPL's RRT*: a tree rewired toward lower cost as it grows"),
    _planner("informed-rrtstar", "InformedRRTstar", "RRT* sampling only where a better path can still be"),
    _planner("bitstar", "BITstar", "batch informed trees: batches of samples searched best-first", _without_pruning),
    _planner("prmstar", "PRMstar", "a roadmap of samples joined to their nearest, searched for the cheapest path",
             search=_roadmap),
]
