"""Speed of the compiled soccer simulator (paper section 2, "The Soccer Simulator").

Figures (``L`` is ``1v1`` or ``3v3``; a *step* is one environment step of the whole match):

* ``sim.L.env_steps_per_s``, ``sim.L.ms_per_game_env``: whole games of two scripted
  ``Opponent(0.5)`` teams via ``Match.play_scripted(..., sense=False)`` (the per-game uniform
  draw included), best of several repeats after a warm-up game, so compile time is excluded.
* ``sim.L.sensing_steps_per_s``, ``sim.L.ms_per_game_sensing``: the same with
  ``sense=True`` (every player's observation computed every step).
* ``sim.L.ms_per_game_uniforms``: of that, the numpy draw of one game's uniforms
  (``Match.uniforms``), a diagnostic.
* ``sim.L.nojit_sensing_steps_per_s``: the sensing game in a subprocess with
  ``NUMBA_DISABLE_JIT=1`` on a shorter run (``sim.t_end`` overridden, see
  ``sim.L.nojit_steps_per_game``); ``sim.L.jit_over_nojit`` is the ratio of the two
  sensing rates.
* ``compile_s.cold``: in a fresh interpreter with an empty ``NUMBA_CACHE_DIR``, seconds for
  ``import soccer``, building a ``Match`` and playing the first game (plus one call of each
  other compiled entry point: ``Match.step``, ``Match.observe``, ``Scripted.act``), so every
  kernel is compiled. ``compile_s.cached``: the same in a new interpreter on that now warm
  cache (best of a few). ``import_s.cached``: the ``import soccer`` + ``Match(...)`` part of
  the cached runs.

Targets (shown in the table, never asserted): 1v1 sensing <= 3 ms per game, 3v3
<= 15 ms, compiled >= 30x the no-JIT path, cached import < 2 s.

Nothing here imports numpy or soccer at module level: the subprocess workers time those imports.
"""

from __future__ import annotations

import sys
import tempfile
import time

from benchmarks.measure import best_and_median, run_in_subprocess
from benchmarks.registry import at_least, at_most, benchmark

PR = 0.5  # both teams are Opponent(0.5)
SEED = 12345

#: Sizes of a full run and of ``--quick`` (a machinery check; its figures mean nothing).
FULL = dict(t_end=None, games=5, repeats=15, nojit_t_end=2000, nojit_repeats=3, cached_runs=5)
QUICK = dict(t_end=200, games=1, repeats=2, nojit_t_end=50, nojit_repeats=1, cached_runs=1)


def _settings(quick: bool) -> dict:
    return QUICK if quick else FULL


def _per_game_s(match, west, east, rng, sense: bool, games: int) -> float:
    t0 = time.perf_counter()
    for _ in range(games):
        match.play_scripted(west, east, rng, sense=sense)
    return (time.perf_counter() - t0) / games


# ---- subprocess workers ----------------------------------------------------------------------
def nojit_worker(team_size: int, t_end: int, repeats: int) -> dict:
    """Seconds per sensing game of ``t_end`` steps with the JIT disabled (run in a subprocess)."""
    import numba
    import numpy as np

    if not numba.config.DISABLE_JIT:
        raise RuntimeError("nojit_worker needs NUMBA_DISABLE_JIT=1")
    from soccer import Match, Opponent

    match = Match(team_size, {"t_end": t_end})
    west = east = Opponent(PR)
    rng = np.random.default_rng(SEED)
    match.play_scripted(west, east, rng, sense=True)  # warm-up (first-call overheads)
    times = [_per_game_s(match, west, east, rng, True, 1) for _ in range(repeats)]
    return {"steps": match.t_end, "best_s": min(times), "t": match.t}


def startup_worker(team_size: int = 1) -> dict:
    """Seconds from before ``import soccer`` to a built Match, and to the end of the first game
    plus one call of every other compiled entry point (run in a fresh subprocess)."""
    if "soccer" in sys.modules or "numba" in sys.modules:
        raise RuntimeError("startup_worker must run in a fresh interpreter")
    t0 = time.perf_counter()
    import numpy as np

    from soccer import Match, Opponent

    match = Match(team_size)
    t_import = time.perf_counter() - t0
    opp = Opponent(PR)
    rng = np.random.default_rng(SEED)
    match.play_scripted(opp, opp, rng, sense=True)
    u = match.uniforms(rng, 1)[0]
    opp.act(match, 0, u)
    match.step(match.actions, u)
    match.observe()
    t_total = time.perf_counter() - t0
    import numba

    return {"import_s": t_import, "total_s": t_total, "numba_cache_dir": numba.config.CACHE_DIR}


# ---- benchmarks ------------------------------------------------------------------------------
def _speed(team_size: int, quick: bool) -> dict[str, float]:
    import numpy as np

    from soccer import Match, Opponent

    cfg = _settings(quick)
    label = f"sim.{team_size}v{team_size}"
    match = Match(team_size, {"t_end": cfg["t_end"]} if cfg["t_end"] else None)
    steps = match.t_end
    west = east = Opponent(PR)
    rng = np.random.default_rng(SEED)
    for sense in (False, True):  # warm-up: compiles or loads the cache, outside the timing
        match.play_scripted(west, east, rng, sense=sense)
    env_s, sensing_s = [], []
    for _ in range(cfg["repeats"]):  # interleaved, so slow drift hits both alike
        env_s.append(_per_game_s(match, west, east, rng, False, cfg["games"]))
        sensing_s.append(_per_game_s(match, west, east, rng, True, cfg["games"]))
    uniforms_s = []
    for _ in range(cfg["repeats"]):
        t0 = time.perf_counter()
        match.uniforms(rng)
        uniforms_s.append(time.perf_counter() - t0)
    env_best, env_median = best_and_median(env_s)
    sen_best, sen_median = best_and_median(sensing_s)

    nojit = run_in_subprocess(
        "benchmarks.sim:nojit_worker",
        {"team_size": team_size, "t_end": cfg["nojit_t_end"], "repeats": cfg["nojit_repeats"]},
        env={"NUMBA_DISABLE_JIT": "1"},
    )
    if nojit["t"] != nojit["steps"]:
        raise RuntimeError(f"no-JIT game stopped at t={nojit['t']}, expected {nojit['steps']}")
    nojit_rate = nojit["steps"] / nojit["best_s"]
    sensing_rate = steps / sen_best
    return {
        f"{label}.steps_per_game": steps,
        f"{label}.env_steps_per_s": steps / env_best,
        f"{label}.ms_per_game_env": 1e3 * env_best,
        f"{label}.ms_per_game_env_median": 1e3 * env_median,
        f"{label}.sensing_steps_per_s": sensing_rate,
        f"{label}.ms_per_game_sensing": 1e3 * sen_best,
        f"{label}.ms_per_game_sensing_median": 1e3 * sen_median,
        f"{label}.ms_per_game_uniforms": 1e3 * min(uniforms_s),
        f"{label}.nojit_steps_per_game": nojit["steps"],
        f"{label}.nojit_sensing_steps_per_s": nojit_rate,
        f"{label}.jit_over_nojit": sensing_rate / nojit_rate,
    }


@benchmark("sim", name="1v1", targets={
    "sim.1v1.ms_per_game_sensing": at_most(3.0),
    "sim.1v1.jit_over_nojit": at_least(30.0),
})
def sim_1v1(*, quick: bool = False) -> dict[str, float]:
    """1v1 games: env only, with sensing, and with the JIT disabled."""
    return _speed(1, quick)


@benchmark("sim", name="3v3", targets={
    "sim.3v3.ms_per_game_sensing": at_most(15.0),
    "sim.3v3.jit_over_nojit": at_least(30.0),
})
def sim_3v3(*, quick: bool = False) -> dict[str, float]:
    """3v3 games: env only, with sensing, and with the JIT disabled."""
    return _speed(3, quick)


@benchmark("sim", name="compile", targets={"import_s.cached": at_most(2.0)})
def compile_times(*, quick: bool = False) -> dict[str, float]:
    """numba compile time, cold (empty cache) and cached, and the cached import time."""
    cfg = _settings(quick)
    with tempfile.TemporaryDirectory(prefix="benchmarks-numba-cache-") as cache:
        env = {"NUMBA_CACHE_DIR": cache, "NUMBA_DISABLE_JIT": None}
        cold = run_in_subprocess("benchmarks.sim:startup_worker", env=env)
        cached = [run_in_subprocess("benchmarks.sim:startup_worker", env=env)
                  for _ in range(cfg["cached_runs"])]
    # soccer._numba_cache keeps the cache in a per-kernel-hash folder below NUMBA_CACHE_DIR
    if not cold["numba_cache_dir"].startswith(cache):
        raise RuntimeError(f"the child used NUMBA_CACHE_DIR={cold['numba_cache_dir']!r}, not {cache!r}")
    return {
        "compile_s.cold": cold["total_s"],
        "compile_s.cached": min(c["total_s"] for c in cached),
        "import_s.cached": min(c["import_s"] for c in cached),
    }
