"""The project's kernel cache (soccer._numba_cache): its own folder, keyed on the kernels'
sources, chosen per checkout or per user, without changing numba's settings or where other
packages' functions are cached."""

import ast
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from soccer import _numba_cache as NC

REPO = Path(__file__).resolve().parents[2]
#: numba's decorators that compile a function
COMPILERS = {"njit", "jit", "generated_jit", "vectorize", "guvectorize", "cfunc", "stencil"}


def _name(path: Path, root: Path = NC.ROOT) -> str:
    return path.relative_to(root).as_posix()


def _project_modules(root: Path = NC.ROOT) -> list[Path]:
    return [p for pkg in NC.PACKAGES for p in sorted((root / pkg).glob("*.py"))]


def _compiles_kernels(path: Path) -> bool:
    """Whether the module defines a function under one of numba's compiling decorators."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for dec in node.decorator_list:
                dec = dec.func if isinstance(dec, ast.Call) else dec
                name = dec.attr if isinstance(dec, ast.Attribute) else getattr(dec, "id", "")
                if name in COMPILERS:
                    return True
    return False


def _imported_files(path: Path, root: Path = NC.ROOT) -> set[str]:
    """The project files (``pkg/module.py``) the module at ``path`` imports anywhere in its
    source (lazy imports in functions included): for ``from pkg import name`` the submodule
    ``name`` if there is one, else the package's ``__init__.py``."""
    def file_of(dotted: str):
        parts = dotted.split(".")
        if parts[0] not in NC.PACKAGES:
            return None
        module = root.joinpath(*parts).with_suffix(".py")
        if module.is_file():
            return module
        package = root.joinpath(*parts, "__init__.py")
        return package if package.is_file() else None

    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        found = []
        if isinstance(node, ast.Import):
            found = [file_of(a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the module's own package upwards
                pkg = path.parent.relative_to(root).parts
                pkg = pkg[:len(pkg) - node.level + 1]
                base = ".".join([*pkg, base] if base else pkg)
            subs = [file_of(f"{base}.{a.name}") for a in node.names]
            found = [s for s in subs if s is not None] if all(subs) else [*filter(None, subs), file_of(base)]
        out |= {_name(f, root) for f in found if f is not None}
    return out


def _kernel_closure(root: Path = NC.ROOT) -> set[str]:
    """The modules that compile kernels and every project module they import, transitively."""
    todo = [_name(p, root) for p in _project_modules(root) if _compiles_kernels(p)]
    seen = set()
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(_imported_files(root / name, root) - seen)
    return seen


def test_the_hash_covers_every_kernel_module_and_what_it_imports():
    """KERNEL_SOURCES is exactly the modules that compile kernels plus every project module they
    import (transitively): a kernel that takes a constant or a function from a module outside
    the list would run stale machine code after that module changes."""
    kernels = {_name(p) for p in _project_modules() if _compiles_kernels(p)}
    assert {"soccer/_kernels.py", "learners/_sweep.py", "learners/_cmac_q.py", "learners/_pipe.py"} <= kernels
    closure = _kernel_closure()
    listed = set(NC.KERNEL_SOURCES)
    assert not closure - listed, f"kernel modules import files outside KERNEL_SOURCES: {sorted(closure - listed)}"
    assert not listed - closure, f"KERNEL_SOURCES lists files no kernel module needs: {sorted(listed - closure)}"
    assert len(NC.KERNEL_SOURCES) == len(listed)
    assert [_name(p) for p in NC.kernel_modules()] == list(NC.KERNEL_SOURCES)
    assert "learners/cmac_model.py" not in listed and "learners/filters.py" not in listed  # plain Python
    assert len(NC.kernel_hash()) == 12 and NC.kernel_hash() == NC.kernel_hash()


def test_the_import_check_sees_an_import_from_outside_the_list(tmp_path):
    """The check above on a copy of the tree in which a kernel module takes a constant from a
    plain module (as the cells once took the factor kinds from learners/filters.py): it fails."""
    root = _copy_tree(tmp_path)
    cells = root / "learners" / "_cmac_cells.py"
    cells.write_text(cells.read_text().replace("from soccer import _kernels as SK",
                                               "from learners.filters import DESIGNS\nfrom soccer import _kernels as SK"))
    closure = _kernel_closure(root)
    assert {"learners/filters.py", "soccer/observation.py"} <= closure - set(NC.KERNEL_SOURCES)


def _copy_tree(tmp_path: Path) -> Path:
    root = tmp_path / "tree"
    for pkg in NC.PACKAGES:
        shutil.copytree(NC.ROOT / pkg, root / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    return root


def test_editing_a_kernel_constant_changes_the_key_and_other_edits_do_not(tmp_path):
    root = _copy_tree(tmp_path)
    key = NC.kernel_hash(root)
    assert key == NC.kernel_hash()
    cells = root / "learners" / "_cmac_cells.py"
    source = cells.read_text()
    assert source.count("FAC_CUTS = 3") == 1
    cells.write_text(source.replace("FAC_CUTS = 3", "FAC_CUTS = 5"))
    assert NC.kernel_hash(root) != key  # the kernels read FAC_CUTS as a compiled-in constant
    cells.write_text(source)
    assert NC.kernel_hash(root) == key
    # plain Python modules, even ones whose text mentions numba, leave the cache as it is
    for name in ("learners/__init__.py", "learners/filters.py", "learners/cmac_model.py", "soccer/sim.py"):
        path = root / name
        path.write_text(path.read_text() + "\n# numba: a comment\n")
    assert NC.kernel_hash(root) == key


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
    """In a fresh process: the project's kernels are cached in cache_dir(), the helpers they inline
    not on their own; a function of another package keeps numba's default place (its own
    __pycache__) and numba's CACHE_DIR is unset."""
    (tmp_path / "other_pkg.py").write_text(textwrap.dedent("""
        from numba import njit

        @njit(cache=True)
        def twice(x):
            return 2 * x
    """))
    script = textwrap.dedent(f"""
        import os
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
        kernels = [f for f in (*vars(K).values(), *vars(_cmac_q).values())
                   if hasattr(f, "_cache") and type(f._cache).__name__ != "NullCache"]  # the cached ones
        print(repr(numba.core.config.CACHE_DIR))
        print(_numba_cache.cache_dir())
        print(sorted({{f._cache._cache_path for f in kernels}}))
        print(other_pkg.twice._cache._cache_path)
        print(sorted(os.listdir(K.play_scripted_game._cache._cache_path)))
    """)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    res = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr
    numba_setting, folder, kernel_paths, other_path, soccer_files = res.stdout.split("\n")[:5]
    assert numba_setting == "''"  # numba's process-wide cache setting untouched
    folder = Path(folder)
    assert folder.parent == REPO / ".numba_cache" and folder.name == NC.kernel_hash()
    kernel_paths = eval(kernel_paths)
    assert len(kernel_paths) == 2 and all(Path(p).parent == folder for p in kernel_paths)  # soccer/, learners/
    assert Path(other_path) == tmp_path / "__pycache__"
    # the game loop is cached; the helpers it inlines are not cached on their own (a cached helper
    # is object code, which a loop compiled in another process could only call, not inline)
    soccer_files = eval(soccer_files)
    assert any(f.startswith("_kernels.play_scripted_game-") for f in soccer_files)
    helpers = ("_kernels._step-", "_kernels.named-", "_kernels.game_step-")
    assert not [f for f in soccer_files if f.startswith(helpers)]
    ours = {p.name.split(".")[0] for p in folder.rglob("*.nbi")}
    assert "_kernels" in ours and "other_pkg" not in ours
    assert list((tmp_path / "__pycache__").glob("other_pkg.twice-*.nbi"))  # numba's default place
