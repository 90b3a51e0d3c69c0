"""The counted segment objective a planner receives: segment times and validity behind a meter, in the budget's unit.

A planner answers the free formulation (problems.free): it asks for the time and validity of segments a -> b,
and of single states. The unit is the waypoint formulation's: one value evaluation reads the path's M samples,
so a segment read at p pieces is charged p / (M - 1). A state check is counted but not charged and never refused:
it reads no terrain, only the map and the zones, which the problem's description already gives. A segment read
once is known to the harness: asking again is free (the cache), and so is the straight segment after start(),
which counts it like a waypoint objective counts its start point. A new segment whose charge would take the
charged total past the budget is refused, so a run never ends charged more than its budget: the segment comes
back invalid at infinite time (a planner's callback cannot raise through the library) and `exhausted` is set.
`spent`, what the planner's termination condition watches, is true once the budget is used up or a read was
refused: the run ends at the first segment that does not fit, since a planner that asks only for longer ones
would otherwise never stop; what it leaves unspent is less than that segment's charge (a map diagonal's at most).
"""
import math
import time

from roverbench.bench.cell.objective import TracePoint
from roverbench.problems import free
from roverbench.problems.description import describe


class CountedSegments:
    """problem's free-formulation segments behind a meter: .segment(ax, ay, bx, by) -> (time, valid),
    .state_valid(x, y), .nseg / .nstate (counted reads), .charged, .spent, .exhausted, .trace (noted best costs),
    .objective_time; .start and .goal (x, y), .map_bounds ((x0, y0), (x1, y1)), .speed_bound, .symmetric."""

    tampered = ""       # nothing of this objective is handed to compiled code a plugin could change

    def __init__(self, problem, max_evals):
        self._segments = free.Segments(problem)     # a ProblemError for a time that does not add up over segments
        self.description = describe(problem)
        self.n = problem.n                          # the budget's scale: the cell's N
        self.max_evals = int(max_evals)
        self.start_xy, self.goal_xy = tuple(map(float, problem.start)), tuple(map(float, problem.goal))
        t = problem.terrain
        self.map_bounds = ((t.x0, t.y0), (t.x1, t.y1))
        self.speed_bound = free.speed_bound(problem)
        self.symmetric = self._segments.symmetric
        self._samples = problem.m - 1               # pieces per charged evaluation
        self._known = {}
        self.nseg = self.nstate = 0
        self.exhausted = False
        self._pieces = 0                            # pieces read: an integer, so the budget's test is exact
        self.trace = []
        self.objective_time = 0.0
        self._clock = time.perf_counter()

    @property
    def charged(self):
        """The segments read so far, in the budget's unit."""
        return self._pieces / self._samples

    @property
    def spent(self):
        """The run is over: the budget is used up, or a new read was refused."""
        return self.exhausted or self._pieces >= self.max_evals * self._samples

    def start(self):
        """Start the clock and read the straight segment (counted once; the trace begins there when it is valid)."""
        self._clock = time.perf_counter()
        cost, valid = self.segment(*self.start_xy, *self.goal_xy)
        if valid:
            self.note_best(cost)

    def segment(self, ax, ay, bx, by):
        """(time [s], valid) of the segment a -> b, counted at its pieces unless already read; (inf, False) once
        the run is spent or when its pieces would take the charged total past the budget."""
        key = (ax, ay, bx, by)
        known = self._known.get(key)
        if known is not None:
            return known
        if self.spent or self._pieces + self._segments.pieces(ax, ay, bx, by) > self.max_evals * self._samples:
            self.exhausted = True
            return math.inf, False
        entered = time.perf_counter()
        cost, pieces, valid = self._segments(ax, ay, bx, by)
        self.objective_time += time.perf_counter() - entered
        self.nseg += 1
        self._pieces += pieces
        self._known[key] = (cost, valid)
        return cost, valid

    def known(self, ax, ay, bx, by):
        """(time, valid) of the segment a -> b if it was read, else None: free, a segment read is the planner's."""
        return self._known.get((ax, ay, bx, by))

    def state_valid(self, x, y):
        """Whether (x, y) is on the map and out of every zone (counted, free: the description's geometry)."""
        self.nstate += 1
        return self._segments.point_valid(x, y)

    def note_best(self, cost):
        """The planner's best solution cost so far (a sum of segment times the harness gave it): a trace point
        when it improves; the harness's own reading of the returned path decides the result."""
        cost = float(cost)
        if math.isfinite(cost) and (not self.trace or cost < self.trace[-1].best):
            self.trace.append(TracePoint(self.nseg, 0, self.charged, time.perf_counter() - self._clock, cost))
