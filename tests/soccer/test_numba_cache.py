"""The project's kernel cache (soccer._numba_cache): its own folder, keyed on the kernels'
sources, chosen per checkout or per user, without changing numba's settings or where other
packages' functions are cached."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from soccer import _numba_cache as NC

REPO = Path(__file__).resolve().parents[2]


def test_the_hash_covers_every_module_that_uses_numba():
    names = {f"{p.parent.name}/{p.name}" for p in NC.kernel_modules()}
    assert {"soccer/_kernels.py", "learners/_cmac.py", "learners/_cmac_q.py", "learners/_pipe.py"} <= names
    assert "learners/cmac_model.py" not in names  # plain Python: editing it keeps the cache
    assert len(NC.kernel_hash()) == 12 and NC.kernel_hash() == NC.kernel_hash()


def test_folder_per_checkout_then_per_user(tmp_path):
    env = {"XDG_CACHE_HOME": str(tmp_path / "xdg")}
    checkout = tmp_path / "checkout"
    checkout.mkdir()
    (checkout / "pyproject.toml").write_text("")
    assert NC.choose_cache_dir(checkout, env, "abc") == checkout / ".numba_cache" / "abc"
    assert (checkout / ".numba_cache" / "abc").is_dir()
    # an installed package (site-packages holds no pyproject.toml): the user's cache folder
    site = tmp_path / "site-packages"
    site.mkdir()
    assert NC.choose_cache_dir(site, env, "abc") == tmp_path / "xdg" / "soccer-farm" / "numba" / "abc"
    assert not (site / ".numba_cache").exists()
    # a checkout whose cache folder cannot be made (here a file is in the way): the user's folder
    blocked = tmp_path / "blocked"
    blocked.mkdir()
    (blocked / "pyproject.toml").write_text("")
    (blocked / ".numba_cache").write_text("")
    assert NC.choose_cache_dir(blocked, env, "abc") == tmp_path / "xdg" / "soccer-farm" / "numba" / "abc"
    # NUMBA_CACHE_DIR chooses the parent folder
    assert NC.choose_cache_dir(checkout, {**env, "NUMBA_CACHE_DIR": str(tmp_path / "n")}, "abc") == \
        tmp_path / "n" / "abc"


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="caches compiled code")
def test_only_the_projects_kernels_go_to_its_folder(tmp_path):
    """In a fresh process: the project's kernels are cached in cache_dir(); a function of another
    package keeps numba's default place (its own __pycache__) and numba's CACHE_DIR is unset."""
    (tmp_path / "other_pkg.py").write_text(textwrap.dedent("""
        from numba import njit

        @njit(cache=True)
        def twice(x):
            return 2 * x
    """))
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(tmp_path)!r})
        import numpy as np
        import numba.core.config
        import soccer
        from soccer import Match, Opponent, _numba_cache
        import other_pkg
        m = Match(1, {{"t_end": 20}})
        m.play_scripted(Opponent(1.0), Opponent(1.0), np.random.default_rng(0))
        assert other_pkg.twice(21) == 42
        from soccer import _kernels as K
        from learners import _cmac_q
        kernels = [f for f in (*vars(K).values(), *vars(_cmac_q).values()) if hasattr(f, "_cache")]
        print(repr(numba.core.config.CACHE_DIR))
        print(_numba_cache.cache_dir())
        print(sorted({{f._cache._cache_path for f in kernels}}))
        print(other_pkg.twice._cache._cache_path)
    """)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    res = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr
    numba_setting, folder, kernel_paths, other_path = res.stdout.split("\n")[:4]
    assert numba_setting == "''"  # numba's process-wide cache setting untouched
    folder = Path(folder)
    assert folder.parent == REPO / ".numba_cache" and folder.name == NC.kernel_hash()
    kernel_paths = eval(kernel_paths)
    assert len(kernel_paths) == 2 and all(Path(p).parent == folder for p in kernel_paths)  # soccer/, learners/
    assert Path(other_path) == tmp_path / "__pycache__"
    ours = {p.name.split(".")[0] for p in folder.rglob("*.nbi")}
    assert "_kernels" in ours and "other_pkg" not in ours
    assert list((tmp_path / "__pycache__").glob("other_pkg.twice-*.nbi"))  # numba's default place
