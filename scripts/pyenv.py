"""The scripts' one way to get their Python packages: import them, or else make a venv (once),
pip-install the pinned packages into it from the registry, and re-run the script inside it.

    import pyenv
    pyenv.ensure(["mcap", "lz4"], ["mcap==1.6.0", "lz4"], VENV, "foreign-mcap")
"""
import importlib, os, subprocess, sys, venv


def ensure(modules, packages, venv_dir, name):
    """Return when every module in `modules` imports; otherwise install `packages` into
    `venv_dir` and exec this script again with the venv's python (never returns then)."""
    try:
        for m in modules:
            importlib.import_module(m)
        return
    except ImportError:
        pass
    py = os.path.join(venv_dir, "bin", "python")
    if os.path.realpath(sys.executable) == os.path.realpath(py):
        sys.exit(f"{name}: packages still missing inside the venv {venv_dir}")
    if not os.path.exists(py):
        venv.create(venv_dir, with_pip=True)
    subprocess.check_call([py, "-m", "pip", "install", "--quiet", *packages])
    os.execv(py, [py, *sys.argv])
