"""Compiled kernels of the soccer simulator (paper section 2; docs/reading.md §1).

Everything that runs per step lives here, compiled by numba (``cache=True``); the Python
wrappers in :mod:`soccer.sim` own the arrays. The same functions run unchanged under
``NUMBA_DISABLE_JIT=1``: that is the readable reference, and a test keeps both paths equal.

State of a match: one :data:`MatchState`, built once by :class:`soccer.sim.Match` (all arrays
preallocated, ``n = 2 * team_size`` players, the west team first):

* ``pos``  float64 (n, 2): player centres.
* ``ori``  float64 (n,):   player orientations in radians.
* ``ball`` float64 (4,):   x, y, direction of motion (radians), speed (units per step).
* ``ist``  int64 (4,):     owner (player index or -1), t, west goals, east goals.
* ``home`` float64 (n + 1, 3): initial x, y, orientation of every player, then the ball.
* ``params`` float64 (N_PARAMS,): the rules (below).

Every rule that the paper leaves open is read from the float64 parameter vector ``params``,
by name (``p = named(params)``, ``p.friction``; the layout ``PARAMS`` below), so a sweep over
``sim.*`` values never recompiles.

Randomness is never drawn here: the caller passes ``u``, float64 (n, 4) uniforms in [0, 1)
per step (``U[t]`` of a (t_end, n, 4) block drawn from a ``numpy.random.Generator``):
column ``U_ORDER`` orders the players' actions, ``U_COIN`` decides random vs. scripted/greedy
action, ``U_PICK`` picks the random action or breaks ties, ``U_NOISE`` is the shot noise.

Game loops (paper section 2: a game of two teams, one scripted opponent). Every compiled game
(the scripted one here, each learner's in ``learners/_*.py``) is the same loop around one
shared, inlined step, :func:`game_step`: the scripted team(s) act, the simulator steps, the
frame is recorded, the players the loop needs sense, and the reward is returned from the
learning side's point of view. So a change of the simulator, of sensing or of the opponents
is made once. A loop takes the match as one :data:`MatchState` ``m``, its work arrays as one
:data:`Scratch` ``s`` and the game as one :data:`Game`; a learner's loop adds only its own
action choice before the step and its learning after it::

    begin_game(m, s, game)
    for t in range(game_length(m)):
        ...                                  # the learning team's actions into s.actions
        r = game_step(m, s, game, t)         # scripted team, step, frame, sensing, reward
        ...                                  # learning from s.obs and r
    return side_score(m, game.side)

The simulator's primitives (:func:`reset_game`, :func:`step`, :func:`sense_all`,
:func:`scripted_actions`) take the arrays they read instead: they are also what Python calls
once per step (``Match.step``, ``Match.observe``, ``Scripted.act``, the environments), and
numba's dispatcher types loose arrays fastest (a namedtuple argument costs about 1 us more
per call; inside compiled code either form is free).
"""

import math
from collections import namedtuple
from enum import IntEnum

from numba import njit

from soccer._layout import Layout

#: The state arrays of one match (see the module docstring), built once by soccer.sim.Match.
MatchState = namedtuple("MatchState", ("pos", "ori", "ball", "ist", "home", "params"))
#: Per-step work arrays of a match: ``actions`` int64 (n,) (every game loop's action vector),
#: ``order`` int64 (n,), ``sd`` float64 (n,), ``si`` int64 (n,) (sorting scratch) and ``obs``
#: float64 (n, obs_dim) (player i's observation in row i).
Scratch = namedtuple("Scratch", ("actions", "order", "sd", "si", "obs"))
#: One game: ``U`` float64 (t_end, n, 4) its uniforms; ``kind`` (west, east) SCRIPT_* per team,
#: SCRIPT_NONE for a team whose actions the loop chooses itself, ``pr`` (west, east) float Pr
#: per team; ``side`` the team rewards are reported for (0 west, 1 east); players
#: ``sense_from <= i < sense_to`` sense after every step; ``traj`` float64 (t_end or 0,
#: frame_size) the recorded frames (replays).
Game = namedtuple("Game", ("U", "kind", "pr", "side", "sense_from", "sense_to", "traj"))

# ---- the parameters ------------------------------------------------------------------------
#: The step's parameters ``params`` float64 (N_PARAMS,): the ``sim.*`` settings, or values
#: derived from them (soccer.config.SimConf; soccer.schema.pack builds the vector: a choice is
#: its option's index, a flag 0 / 1). A kernel reads them by name from the vector's record
#: view, ``p = named(params)``: ``p.length`` is ``sim.field.length``.
PARAMS = Layout()
PARAMS.slot("field.length")
PARAMS.slot("field.width")
PARAMS.slot("goal_width")
PARAMS.slot("player_radius")
PARAMS.slot("ball_radius")
PARAMS.slot("move_step")
PARAMS.slot("shot_speed")
PARAMS.slot("friction")
# half-width of the shot-angle noise, radians
PARAMS.slot("shot_noise", lambda sim: math.radians(sim.shot_noise_deg))
# the good program's "facing" tolerance, radians
PARAMS.slot("facing_tol", lambda sim: math.radians(sim.facing_tol_deg))
PARAMS.slot("catch")  # a Catch code
PARAMS.slot("owned_ball")  # an OwnedBall code
PARAMS.slot("steal_on_touch")  # 0/1: an opponent touching an owned ball takes it
PARAMS.slot("mates_block")  # 0/1: team-mates collide with each other
PARAMS.slot("t_end")


# ---- the choices of sim.*: each option's name is the setting's value, its value the kernel's code
class Catch(IntEnum):
    """``sim.catch``: when a player gets a free ball (docs/reading.md §1.5)."""

    end_of_step = 0
    swept = 1


class OwnedBall(IntEnum):
    """``sim.owned_ball``: where an owned ball sits."""

    front = 0
    centre = 1


class Side(IntEnum):
    """``sim.learner_side``: the side the learning team plays (a kernel's ``side``)."""

    west = 0
    east = 1


class DistScale(IntEnum):
    """``sim.dist_scale``: what distances are divided by."""

    diagonal = 0
    length = 1


def distance_unit(sim) -> float:
    """What distances are divided by, from the typed ``sim`` (:class:`soccer.config.SimConf`):
    the field's diagonal (``sim.dist_scale=diagonal``) or its length."""
    if DistScale[sim.dist_scale] is DistScale.diagonal:
        return math.hypot(sim.field.length, sim.field.width)
    return sim.field.length


PARAMS.slot("dist_scale", distance_unit)
PARAMS.slot("speed_scale", lambda sim: sim.shot_speed)  # ball speed is divided by this
N_PARAMS = PARAMS.size
#: ``params`` as one record of float64 fields (PARAMS.names), the vector's own memory.
_as_record = PARAMS.reader()

# ---- actions (docs/reading.md §1.3) -------------------------------------------------------
GO_FORWARD = 0
TURN_TO_BALL = 1
TURN_TO_GOAL = 2
SHOOT = 3
N_ACTIONS = 4
IDLE = -1  # not a learner action: the "team that never moves" of the calibration table

# ---- per-step uniform columns -----------------------------------------------------------
U_ORDER = 0
U_COIN = 1
U_PICK = 2
U_NOISE = 3
N_U = 4

# ---- integer state ------------------------------------------------------------------------
I_OWNER = 0
I_T = 1
I_WEST = 2
I_EAST = 3

# ---- scripted team policies -------------------------------------------------------------
SCRIPT_OPPONENT = 0  # Opponent(Pr): random with probability Pr, else the good program
SCRIPT_STILL = 1  # never moves
SCRIPT_FORWARD = 2  # always go_forward
SCRIPT_NONE = -1  # not scripted: the game loop chooses this team's actions (a learner)

TWO_PI = 2.0 * math.pi

# ---- compile options ----------------------------------------------------------------------
# Every kernel that never allocates is compiled without numba's reference counting (NRT),
# with ``_nrt=False``, the option numba's own non-allocating helpers use: with NRT every array
# argument, array view and call costs an atomic incref/decref pair, which was about half of a
# step's time. The game loops allocate nothing (the Python wrappers own every array, scratch
# included), so they run without NRT too. Small hot helpers are ``INLINE``: also marked for LLVM to inline
# (``forceinline``; numba's own ``inline="always"`` does the same at its IR level but retypes
# the body at every call site, which tripled the compile time of ``step``). They are not cached
# on their own: a function loaded from numba's cache is object code, which a caller compiled in
# another process links as a call and LLVM cannot inline, so whichever process compiled a helper
# first (a test calling it, another farm worker) would decide whether later kernels inline it
# (measured: 1v1 games 1.17x slower on a cache the test suite had filled; docs/speed.md);
# uncached, a helper is compiled, with its IR, in the process that compiles its caller, and the
# caller's cache entry holds it inlined. A cached entry point that compiled
# loops also need has an ``INLINE`` body beside it (:func:`step` and :func:`_step`).
# Neither option changes a result; NUMBA_DISABLE_JIT=1 ignores both.
NO_NRT = dict(cache=True, _nrt=False)
INLINE = dict(cache=False, _nrt=False, forceinline=True)


@njit(**INLINE)
def named(params):
    """The parameters float64 (N_PARAMS,) by name: ``params``' record view (a numba record:
    ``p.friction`` is one load, as ``params[7]`` is; :meth:`~soccer._layout.Layout.reader`).
    The per-step entry points still take the vector, which numba's dispatcher types faster than
    a structured array (by about 0.15 us a call from Python)."""
    return _as_record(params)


@njit(**INLINE)
def wrap_2pi(a):
    """Angle in [0, 2*pi) (float64); guards the float case where ``a % 2pi == 2pi``.

    Bit-identical to ``a % TWO_PI`` (then the guard), but without the fmod call for the
    ranges the simulator produces: [-4pi, -2pi) takes two adds (the first exact, as fmod's
    remainder is), [-2pi, 0) one, [0, 2pi) is returned as it is
    (``+ 0.0`` turns -0.0 into 0.0, as ``%`` does) and [2pi, 4pi) takes one exact subtraction
    (Sterbenz); anything else falls back to ``%``."""
    if a < 0.0:
        if a < -TWO_PI and a >= -2.0 * TWO_PI:
            a += TWO_PI  # exact (Sterbenz), as fmod's remainder is
        if a >= -TWO_PI:
            a += TWO_PI
            if a >= TWO_PI:  # a tiny negative a rounds up to 2pi
                a -= TWO_PI
            return a
    elif a < TWO_PI:
        return a + 0.0
    elif a < 2.0 * TWO_PI:
        return a - TWO_PI
    a = a % TWO_PI
    if a >= TWO_PI:
        a -= TWO_PI
    return a


@njit(**INLINE)
def angle_diff(a, b):
    """Smallest absolute difference between two angles, in [0, pi]."""
    d = wrap_2pi(a - b)
    if d > math.pi:
        d = TWO_PI - d
    return d


@njit(**INLINE)
def goal_x(team, p):
    """x of the goal line that ``team`` (0 west, 1 east) attacks."""
    if team == 0:
        return p.length
    return 0.0


@njit(**INLINE)
def in_mouth(y, p):
    half_w = 0.5 * p.width
    return abs(y - half_w) <= 0.5 * p.goal_width


@njit(**INLINE)
def reset_positions(pos, ori, ball, ist, home):
    """Kick-off: every player and the ball back to ``home``; t and score are kept."""
    n = pos.shape[0]
    for i in range(n):
        pos[i, 0] = home[i, 0]
        pos[i, 1] = home[i, 1]
        ori[i] = home[i, 2]
    ball[0] = home[n, 0]
    ball[1] = home[n, 1]
    ball[2] = home[n, 2]
    ball[3] = 0.0
    ist[I_OWNER] = -1


@njit(**NO_NRT)
def reset_game(pos, ori, ball, ist, home):
    """A new game: kick-off positions, t = 0, score 0-0."""
    reset_positions(pos, ori, ball, ist, home)
    ist[I_T] = 0
    ist[I_WEST] = 0
    ist[I_EAST] = 0


@njit(**INLINE)
def _goal_of_ball(ball, p):
    """+1 if the ball's centre is past the east goal line inside the mouth (west scores),
    -1 past the west line (east scores), 0 otherwise."""
    if not in_mouth(ball[1], p):
        return 0
    if ball[0] > p.length:
        return 1
    if ball[0] < 0.0:
        return -1
    return 0


@njit(**INLINE)
def _place_owned_ball(pos, ori, ball, owner, p):
    """Put the owned ball where its owner carries it; return the goal code (+1/-1/0).

    A carried ball stays inside the field except through a goal mouth."""
    if p.owned_ball == OwnedBall.centre.value:  # (.value: numba compares a float with an int, not an IntEnum)
        ball[0] = pos[owner, 0]
        ball[1] = pos[owner, 1]
    else:
        reach = p.player_radius + p.ball_radius
        ball[0] = pos[owner, 0] + reach * math.cos(ori[owner])
        ball[1] = pos[owner, 1] + reach * math.sin(ori[owner])
    ball[2] = ori[owner]
    ball[3] = 0.0
    rb = p.ball_radius
    g = _goal_of_ball(ball, p)
    if g != 0:
        return g
    if not in_mouth(ball[1], p):
        ball[0] = min(max(ball[0], rb), p.length - rb)
    ball[1] = min(max(ball[1], rb), p.width - rb)
    return 0


@njit(**INLINE)
def _touches_ball(pos, i, ball, p):
    dx = ball[0] - pos[i, 0]
    dy = ball[1] - pos[i, 1]
    reach = p.player_radius + p.ball_radius
    return dx * dx + dy * dy < reach * reach


@njit(**INLINE)
def _nearest_toucher(pos, ball, p, exclude, team_only):
    """Index of the player nearest the ball among those touching it, or -1.

    ``exclude`` is never chosen; ``team_only`` >= 0 restricts the choice to that team."""
    n = pos.shape[0]
    ts = n // 2
    best = -1
    best_d2 = 0.0
    reach = p.player_radius + p.ball_radius
    for j in range(n):
        if j == exclude:
            continue
        if team_only >= 0 and j // ts != team_only:
            continue
        dx = ball[0] - pos[j, 0]
        dy = ball[1] - pos[j, 1]
        d2 = dx * dx + dy * dy
        if d2 < reach * reach and (best < 0 or d2 < best_d2):
            best = j
            best_d2 = d2
    return best


@njit(**INLINE)
def _go_forward(pos, ori, ball, ist, i, p):
    """Move player i by p.move_step along its orientation; return the goal code of a carried ball."""
    n = pos.shape[0]
    ts = n // 2
    rp = p.player_radius
    nx = pos[i, 0] + p.move_step * math.cos(ori[i])
    ny = pos[i, 1] + p.move_step * math.sin(ori[i])
    nx = min(max(nx, rp), p.length - rp)
    ny = min(max(ny, rp), p.width - rp)
    contact = 2.0 * rp
    for j in range(n):
        if j == i:
            continue
        if p.mates_block == 0.0 and j // ts == i // ts:
            continue
        dx = nx - pos[j, 0]
        dy = ny - pos[j, 1]
        if dx * dx + dy * dy < contact * contact:
            # Bounce back to the old position; the ball changes hands if either owned it.
            owner = ist[I_OWNER]
            if owner == i:
                ist[I_OWNER] = j
                return _place_owned_ball(pos, ori, ball, j, p)
            if owner == j:
                ist[I_OWNER] = i
                return _place_owned_ball(pos, ori, ball, i, p)
            return 0
    pos[i, 0] = nx
    pos[i, 1] = ny
    if ist[I_OWNER] == i:
        return _place_owned_ball(pos, ori, ball, i, p)
    return 0


@njit(**INLINE)
def _turn_to(pos, ori, ball, ist, i, tx, ty, p):
    dx = tx - pos[i, 0]
    dy = ty - pos[i, 1]
    if dx != 0.0 or dy != 0.0:
        ori[i] = wrap_2pi(math.atan2(dy, dx))
    if ist[I_OWNER] == i:
        return _place_owned_ball(pos, ori, ball, i, p)
    return 0


@njit(**INLINE)
def _segment_hit(x0, y0, dx, dy, cx, cy, reach):
    """First s in [0, 1] with |(x0, y0) + s (dx, dy) - (cx, cy)| <= reach, or -1."""
    fx = x0 - cx
    fy = y0 - cy
    c = fx * fx + fy * fy - reach * reach
    if c <= 0.0:
        return 0.0
    a = dx * dx + dy * dy
    if a == 0.0:
        return -1.0
    b = 2.0 * (fx * dx + fy * dy)
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return -1.0
    s = (-b - math.sqrt(disc)) / (2.0 * a)
    if s < 0.0 or s > 1.0:
        return -1.0
    return s


@njit(**INLINE)
def _move_free_ball(pos, ball, ist, p, shooter):
    """Move a free ball one step: swept catch (optional), goals, wall reflection, friction.

    Returns the goal code. On a swept catch the ball stops at the contact point."""
    speed = ball[3]
    if speed <= 0.0:
        return 0
    L = p.length
    W = p.width
    rb = p.ball_radius
    dx = speed * math.cos(ball[2])
    dy = speed * math.sin(ball[2])
    x0 = ball[0]
    y0 = ball[1]
    if p.catch == Catch.swept.value:
        n = pos.shape[0]
        reach = p.player_radius + rb
        best = -1
        best_s = 2.0
        for j in range(n):
            if j == shooter:
                continue
            s = _segment_hit(x0, y0, dx, dy, pos[j, 0], pos[j, 1], reach)
            if s >= 0.0 and s < best_s:
                best = j
                best_s = s
        if best >= 0:
            ball[0] = x0 + best_s * dx
            ball[1] = y0 + best_s * dy
            ist[I_OWNER] = best
            return 0  # the caller places the ball at its new owner
    x = x0 + dx
    y = y0 + dy
    # Goal lines: the centre crosses x = 0 or x = L inside the mouth (y where it crosses).
    if x > L and x0 <= L:
        yc = y0 + (L - x0) / dx * dy
        if in_mouth(yc, p):
            ball[0] = x
            ball[1] = y
            return 1
    if x < 0.0 and x0 >= 0.0:
        yc = y0 + (0.0 - x0) / dx * dy
        if in_mouth(yc, p):
            ball[0] = x
            ball[1] = y
            return -1
    direction = ball[2]
    if not in_mouth(y, p):
        if x < rb:
            x = 2.0 * rb - x
            direction = math.pi - direction
        elif x > L - rb:
            x = 2.0 * (L - rb) - x
            direction = math.pi - direction
    if y < rb:
        y = 2.0 * rb - y
        direction = -direction
    elif y > W - rb:
        y = 2.0 * (W - rb) - y
        direction = -direction
    ball[0] = x
    ball[1] = y
    ball[2] = wrap_2pi(direction)
    ball[3] = max(speed - p.friction, 0.0)
    return 0


@njit(**INLINE)
def _sort_order(u, order):
    """order := argsort(u[:, U_ORDER]) (insertion sort; n <= 6)."""
    n = order.shape[0]
    for i in range(n):
        order[i] = i
    for i in range(1, n):
        k = order[i]
        key = u[k, U_ORDER]
        j = i - 1
        while j >= 0 and u[order[j], U_ORDER] > key:
            order[j + 1] = order[j]
            j -= 1
        order[j + 1] = k


@njit(**INLINE)
def _score(pos, ori, ball, ist, home, g):
    if g > 0:
        ist[I_WEST] += 1
    else:
        ist[I_EAST] += 1
    reset_positions(pos, ori, ball, ist, home)


@njit(**NO_NRT)
def step(pos, ori, ball, ist, home, params, actions, u, order):
    """One time step: every player acts once in random order, then the ball moves.

    actions: int64 (n,), in {0..3} or IDLE. u: float64 (n, 4) uniforms of this step.
    order: int64 (n,) scratch. Returns +1 if the west team scored this step, -1 if the east
    team did, else 0. A goal ends the step (the remaining actions are not executed) and
    resets every player and the ball; t advances by one either way.

    The entry point from Python; compiled game loops step with :func:`_step`, inlined.
    """
    return _step(pos, ori, ball, ist, home, params, actions, u, order)


@njit(**INLINE)
def _step(pos, ori, ball, ist, home, params, actions, u, order):
    """:func:`step`, inlined into the game loops (:func:`game_step`): a call to the cached
    entry point would be a call into object code, which LLVM cannot inline (``INLINE``)."""
    p = named(params)
    n = pos.shape[0]
    ts = n // 2
    _sort_order(u, order)
    shooter = -1
    g = 0
    for k in range(n):
        i = order[k]
        a = actions[i]
        team = i // ts
        if a == GO_FORWARD:
            g = _go_forward(pos, ori, ball, ist, i, p)
        elif a == TURN_TO_BALL:
            if ist[I_OWNER] != i:
                g = _turn_to(pos, ori, ball, ist, i, ball[0], ball[1], p)
        elif a == TURN_TO_GOAL:
            g = _turn_to(pos, ori, ball, ist, i, goal_x(team, p), 0.5 * p.width, p)
        elif a == SHOOT:
            if ist[I_OWNER] == i:
                noise = (2.0 * u[i, U_NOISE] - 1.0) * p.shot_noise
                ori[i] = wrap_2pi(ori[i] + noise)
                ist[I_OWNER] = -1
                ball[2] = ori[i]
                ball[3] = p.shot_speed
                shooter = i
        if g != 0:
            _score(pos, ori, ball, ist, home, g)
            ist[I_T] += 1
            return g
        owner = ist[I_OWNER]
        if owner < 0:
            # Positions only: the acting player picks up a free ball it touches.
            if i != shooter and _touches_ball(pos, i, ball, p):
                ist[I_OWNER] = i
                g = _place_owned_ball(pos, ori, ball, i, p)
        elif p.steal_on_touch != 0.0 and team != owner // ts and _touches_ball(pos, i, ball, p):
            # Like pick-up, only the acting player takes the ball: were every touching
            # opponent checked after every action, the old owner (left touching the ball now in
            # front of the thief) would take it straight back within the same step.
            ist[I_OWNER] = i
            g = _place_owned_ball(pos, ori, ball, i, p)
        if g != 0:
            _score(pos, ori, ball, ist, home, g)
            ist[I_T] += 1
            return g
    if ist[I_OWNER] < 0:
        g = _move_free_ball(pos, ball, ist, p, shooter)
        if g == 0:
            if ist[I_OWNER] < 0:
                j = _nearest_toucher(pos, ball, p, shooter, -1)
                if j >= 0:
                    ist[I_OWNER] = j
            if ist[I_OWNER] >= 0:
                g = _place_owned_ball(pos, ori, ball, ist[I_OWNER], p)
        if g != 0:
            _score(pos, ori, ball, ist, home, g)
    ist[I_T] += 1
    return g


# ---- sensing (docs/reading.md §1.10: observation vector) -----------------------------------
@njit(**INLINE)
def _polar(px, py, ref_angle, tx, ty, scale, out, k):
    dx = tx - px
    dy = ty - py
    out[k] = min(math.sqrt(dx * dx + dy * dy) / scale, 1.0)
    out[k + 1] = wrap_2pi(math.atan2(dy, dx) - ref_angle)


@njit(**NO_NRT)
def obs_dim(team_size):
    return 14 + 2 * (2 * team_size - 1)


@njit(**INLINE)
def _sense_into(pos, ori, ball, ist, p, i, out, scratch_d, scratch_i, dist_w, ang_w, dist_e, ang_e):
    """``sense`` of player i, given the goals as seen from the ball: (dist_w, ang_w) for the
    west goal and (dist_e, ang_e) for the east one (the same for every player)."""
    n = pos.shape[0]
    ts = n // 2
    team = i // ts
    owner = ist[I_OWNER]
    out[0] = 1.0 if owner == i else 0.0
    out[1] = 1.0 if (owner >= 0 and owner != i and owner // ts == team) else 0.0
    out[2] = 1.0 if (owner >= 0 and owner // ts != team) else 0.0
    scale = p.dist_scale
    cy = 0.5 * p.width
    own_x = goal_x(1 - team, p)
    opp_x = goal_x(team, p)
    px = pos[i, 0]
    py = pos[i, 1]
    oi = ori[i]
    _polar(px, py, oi, own_x, cy, scale, out, 3)
    _polar(px, py, oi, opp_x, cy, scale, out, 5)
    _polar(px, py, oi, ball[0], ball[1], scale, out, 7)
    if team == 0:  # own goal west, opponent goal east
        out[9] = dist_w
        out[10] = ang_w
        out[11] = dist_e
        out[12] = ang_e
    else:
        out[9] = dist_e
        out[10] = ang_e
        out[11] = dist_w
        out[12] = ang_w
    out[13] = min(ball[3] / p.speed_scale, 1.0)
    k = 14
    for grp in range(2):
        g_team = team if grp == 0 else 1 - team
        m = 0
        for j in range(g_team * ts, (g_team + 1) * ts):
            if j == i:
                continue
            dx = pos[j, 0] - px
            dy = pos[j, 1] - py
            scratch_d[m] = dx * dx + dy * dy
            scratch_i[m] = j
            m += 1
        # insertion sort by distance (stable: index order on ties)
        for a in range(1, m):
            dk = scratch_d[a]
            ik = scratch_i[a]
            b = a - 1
            while b >= 0 and scratch_d[b] > dk:
                scratch_d[b + 1] = scratch_d[b]
                scratch_i[b + 1] = scratch_i[b]
                b -= 1
            scratch_d[b + 1] = dk
            scratch_i[b + 1] = ik
        for a in range(m):
            j = scratch_i[a]
            _polar(px, py, oi, pos[j, 0], pos[j, 1], scale, out, k)
            k += 2


@njit(**INLINE)
def _ball_goal_polar(ball, p, gx):
    """Distance and angle of the goal centre (gx, width / 2) seen from the ball, relative to
    the ball's direction of motion (what ``_polar`` computes)."""
    dx = gx - ball[0]
    dy = 0.5 * p.width - ball[1]
    d = min(math.sqrt(dx * dx + dy * dy) / p.dist_scale, 1.0)
    return d, wrap_2pi(math.atan2(dy, dx) - ball[2])


@njit(**INLINE)
def _sense_players(pos, ori, ball, ist, p, obs, scratch_d, scratch_i, first, stop):
    """Observations of the players first <= i < stop into obs[i] (obs float64 (n, obs_dim)).
    The goals as seen from the ball are the same for every player and computed once."""
    if first >= stop:
        return
    dist_w, ang_w = _ball_goal_polar(ball, p, 0.0)
    dist_e, ang_e = _ball_goal_polar(ball, p, p.length)
    for i in range(first, stop):
        _sense_into(pos, ori, ball, ist, p, i, obs[i], scratch_d, scratch_i, dist_w, ang_w, dist_e, ang_e)


@njit(**NO_NRT)
def sense_all(pos, ori, ball, ist, params, obs, scratch_d, scratch_i):
    """Observations of every player: obs float64 (n, obs_dim), in docs/reading.md §1.10 order.
    scratch_d float64 (n,), scratch_i int64 (n,): preallocated work arrays."""
    _sense_players(pos, ori, ball, ist, named(params), obs, scratch_d, scratch_i, 0, pos.shape[0])


# ---- scripted policies ------------------------------------------------------------------
@njit(**INLINE)
def good_action(pos, ori, ball, ist, p, i):
    """The paper's good program for player i (docs/reading.md §1.11)."""
    ts = pos.shape[0] // 2
    tol = p.facing_tol
    if ist[I_OWNER] == i:
        tx = goal_x(i // ts, p)
        ty = 0.5 * p.width
        if angle_diff(math.atan2(ty - pos[i, 1], tx - pos[i, 0]), ori[i]) > tol:
            return TURN_TO_GOAL
        return SHOOT
    dx = ball[0] - pos[i, 0]
    dy = ball[1] - pos[i, 1]
    if (dx != 0.0 or dy != 0.0) and angle_diff(math.atan2(dy, dx), ori[i]) > tol:
        return TURN_TO_BALL
    return GO_FORWARD


@njit(**NO_NRT)
def scripted_actions(pos, ori, ball, ist, params, team, kind, pr, u, actions):
    """Fill ``actions`` of ``team``'s players with a scripted policy (SCRIPT_*)."""
    _scripted_actions(pos, ori, ball, ist, named(params), team, kind, pr, u, actions)


@njit(**INLINE)
def _scripted_actions(pos, ori, ball, ist, p, team, kind, pr, u, actions):
    """:func:`scripted_actions`, inlined into the game step: as a call (with every array's
    pointer, shape and strides as arguments, twice a step) it cost a 1v1 scripted game about a
    fifth of its time."""
    ts = pos.shape[0] // 2
    for i in range(team * ts, (team + 1) * ts):
        if kind == SCRIPT_STILL:
            actions[i] = IDLE
        elif kind == SCRIPT_FORWARD:
            actions[i] = GO_FORWARD
        elif u[i, U_COIN] < pr:
            actions[i] = min(int(u[i, U_PICK] * N_ACTIONS), N_ACTIONS - 1)
        else:
            actions[i] = good_action(pos, ori, ball, ist, p, i)


# ---- trajectories (replays) -------------------------------------------------------------
@njit(cache=True)
def frame_size(n):
    """Floats per trajectory frame: x, y and orientation of n players, ball x, y, owner,
    west goals, east goals."""
    return 3 * n + 5


@njit(**INLINE)
def record_frame(m, traj, t):
    """traj[t] := the state of the match ``m`` after step t (a no-op when traj has no row t:
    unrecorded games pass an empty (0, frame) array and pay one comparison per step)."""
    if t >= traj.shape[0]:
        return
    pos, ori, ball, ist = m.pos, m.ori, m.ball, m.ist
    n = pos.shape[0]
    row = traj[t]
    for i in range(n):
        row[2 * i] = pos[i, 0]
        row[2 * i + 1] = pos[i, 1]
        row[2 * n + i] = ori[i]
    row[3 * n] = ball[0]
    row[3 * n + 1] = ball[1]
    row[3 * n + 2] = ist[I_OWNER]
    row[3 * n + 3] = ist[I_WEST]
    row[3 * n + 4] = ist[I_EAST]


# ---- the game step every game loop shares -----------------------------------------------
@njit(**INLINE)
def _sense_game(m, s, game, p):
    """The observations of the players ``game`` senses, into s.obs (``p``: the match's
    parameters by name)."""
    _sense_players(m.pos, m.ori, m.ball, m.ist, p, s.obs, s.sd, s.si, game.sense_from, game.sense_to)


@njit(**INLINE)
def begin_game(m, s, game):
    """Kick-off of a new game and the first observations of the players ``game`` senses."""
    reset_game(m.pos, m.ori, m.ball, m.ist, m.home)
    _sense_game(m, s, game, named(m.params))


@njit(**INLINE)
def game_step(m, s, game, t):
    """Step t of a game, after the caller has put its own team's actions into s.actions.

    The scripted teams (``game.kind[team] != SCRIPT_NONE``) choose their actions, the
    simulator steps (:func:`step`, uniforms ``game.U[t]``), the frame is recorded into
    ``game.traj`` and the players ``game.sense_from <= i < game.sense_to`` sense the new
    state into s.obs. Returns the step's reward of the team ``game.side``: +1.0 if it scored,
    -1.0 if it conceded, else 0.0 (so ``r != 0`` is a goal)."""
    u = game.U[t]
    p = named(m.params)
    for team in range(2):
        if game.kind[team] != SCRIPT_NONE:
            _scripted_actions(m.pos, m.ori, m.ball, m.ist, p, team, game.kind[team], game.pr[team], u, s.actions)
    g = _step(m.pos, m.ori, m.ball, m.ist, m.home, m.params, s.actions, u, s.order)
    record_frame(m, game.traj, t)
    _sense_game(m, s, game, p)
    return float(g) if game.side == 0 else -float(g)


@njit(**INLINE)
def game_length(m):
    """Steps of a game (``sim.t_end``)."""
    return int(named(m.params).t_end)


@njit(**INLINE)
def side_score(m, side):
    """(goals for, goals against) of the team ``side`` (0 west, 1 east)."""
    west = m.ist[I_WEST]
    east = m.ist[I_EAST]
    if side == 0:
        return west, east
    return east, west


@njit(**NO_NRT)
def play_scripted_game(m, s, game):
    """A whole game of two scripted teams (``game.kind``, ``game.pr``: SCRIPT_* kind and Pr
    per team, west first) inside compiled code; ``game`` senses every player each step for
    benchmarks and tests, or none. The score is in ``m.ist``."""
    begin_game(m, s, game)
    for t in range(game_length(m)):
        game_step(m, s, game, t)
