"""Drawing the field of paper section 2 (Fig. 1) with matplotlib: one frame at a time.

:class:`Pitch` draws the field, goals, players (a disc and an orientation line each) and the
ball onto a matplotlib ``Axes`` and moves them to one frame; the replay animation
(:mod:`orchestration.replay`) and the envs' ``render_mode="rgb_array"`` (:mod:`soccer.env`,
:mod:`soccer.task`) both draw with it. :class:`RgbArray` renders frames off-screen with the
Agg canvas (no window, no pyplot state).
"""

from __future__ import annotations

import numpy as np

#: the learner's team is blue, the other red (the replay's colours)
BLUE, RED = "tab:blue", "tab:red"


def check_render_mode(render_mode, allowed) -> None:
    """An env's ``render_mode`` must be None or one of ``allowed`` (its metadata's modes)."""
    if render_mode is not None and render_mode not in allowed:
        raise ValueError(f"render_mode: {render_mode!r} is not allowed (allowed: None | {' | '.join(allowed)})")


def caption(t: int, score, game: int | None = None) -> str:
    """The text above a frame: ``[game g   ]t = T   west W : E east``."""
    w, e = (int(s) for s in score)
    return ("" if game is None else f"game {game}   ") + f"t = {int(t):4d}   west {w} : {e} east"


class Pitch:
    """The field with ``2 * team_size`` players and the ball on ``ax``; :meth:`show` moves them.

    ``sim``: the ``sim.*`` config (field, goal width, radii). ``blue_side``: 0 draws the west
    team blue and the east red, 1 the other way round (the learner's team is blue)."""

    def __init__(self, ax, sim, team_size: int, blue_side: int = 0):
        from matplotlib.patches import Circle

        self.n = 2 * int(team_size)
        L, W, gw = sim.field.length, sim.field.width, sim.goal_width
        self.rp = sim.player_radius
        ax.set_xlim(-0.2, L + 0.2)
        ax.set_ylim(-0.1, W + 0.1)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.plot([0, L, L, 0, 0], [0, 0, W, W, 0], color="k", lw=1)
        for x in (0.0, L):
            ax.plot([x, x], [W / 2 - gw / 2, W / 2 + gw / 2], color="gold", lw=4)
        sides = [BLUE, RED] if blue_side == 0 else [RED, BLUE]
        colors = [sides[0]] * team_size + [sides[1]] * team_size
        self.players = [ax.add_patch(Circle((0, 0), self.rp, color=c)) for c in colors]
        self.heads = [ax.plot([], [], color="k", lw=1)[0] for _ in range(self.n)]
        self.ball = ax.add_patch(Circle((0, 0), sim.ball_radius, color="k", zorder=5))
        self.text = ax.text(0.5, 1.02, "", transform=ax.transAxes, ha="center", fontsize=10)

    def show(self, pos: np.ndarray, ori: np.ndarray, ball: np.ndarray, text: str = "") -> list:
        """Move the artists to one frame: ``pos`` float (n, 2), ``ori`` float (n,) radians,
        ``ball`` float (2,) x, y; returns the changed artists (for ``FuncAnimation``)."""
        reach = 1.6 * self.rp
        for i in range(self.n):
            x, y = pos[i]
            self.players[i].center = (x, y)
            self.heads[i].set_data([x, x + reach * np.cos(ori[i])], [y, y + reach * np.sin(ori[i])])
        self.ball.center = (ball[0], ball[1])
        self.text.set_text(text)
        return [*self.players, *self.heads, self.ball, self.text]


class RgbArray:
    """Off-screen frames of a match: call with a :class:`soccer.Match` for uint8 (H, W, 3).

    Width x height is ``figsize * dpi`` pixels (480 x 276 by default), the same for every
    frame. One figure is kept and redrawn, so a frame costs one Agg draw."""

    def __init__(self, sim, team_size: int, blue_side: int = 0, figsize=(8.0, 4.6), dpi: int = 60):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.figure = Figure(figsize=figsize, dpi=dpi)
        self.figure.subplots_adjust(left=0.01, right=0.99, bottom=0.02, top=0.9)  # room for the caption only
        self.canvas = FigureCanvasAgg(self.figure)
        self.pitch = Pitch(self.figure.add_subplot(), sim, team_size, blue_side)

    def frame(self, pos, ori, ball, text: str = "") -> np.ndarray:
        """One frame of the given state (see :meth:`Pitch.show`): uint8 (H, W, 3)."""
        self.pitch.show(pos, ori, ball, text)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()

    def __call__(self, match) -> np.ndarray:
        """The current state of ``match`` with its time and score: uint8 (H, W, 3)."""
        return self.frame(match.pos, match.ori, match.ball[:2], caption(match.t, match.score))

    def close(self) -> None:
        self.figure.clear()


class MatchViews:
    """``snapshot``, ``render`` and ``close`` of an env over one :class:`soccer.Match`
    (``self._match``) drawn by an :class:`RgbArray` (``self._frames``, None without rendering)."""

    _frames: RgbArray | None = None

    def snapshot(self) -> dict:
        """``t``, ``score`` (west, east), ``players`` (n x 2), ``orientations`` (n), ``ball`` (2),
        ``ball_speed``, ``owner`` (player index, west first, or -1)."""
        return self._match.snapshot()

    def render(self):
        """The current frame, uint8 (H, W, 3), with ``render_mode="rgb_array"``; else None."""
        return None if self._frames is None else self._frames(self._match)

    def close(self):
        if self._frames is not None:
            self._frames.close()
            self._frames = None
