"""Off-screen OpenGL for MuJoCo: pick the backend, open a context, or say in one line why not.

``MUJOCO_GL`` names the backend; when it is unset this module sets it to ``egl`` before MuJoCo is
imported (MuJoCo and dm_control read it at import time; ``glfw`` would need a display).
``mujoco`` below is the module imported under that setting, or None when the import failed (a
``MUJOCO_GL`` naming an unknown or missing backend): ``open_gl_context`` then explains.
"""
from __future__ import annotations

import os
import subprocess
import sys

#: Off-screen backends tried, in order, when MUJOCO_GL is unset.
GL_BACKENDS = ("egl", "osmesa")
GL_INSTALL_HINT = ("install one, e.g. on Debian/Ubuntu `apt-get install libegl1 libgl1-mesa-dri` (EGL/Mesa, "
                   "MUJOCO_GL=egl) or `apt-get install libosmesa6` (OSMesa, MUJOCO_GL=osmesa)")

if not os.environ.get("MUJOCO_GL", "").strip() and "mujoco" not in sys.modules:
    os.environ["MUJOCO_GL"] = "egl"

try:
    import mujoco
except Exception as _exc:  # a MUJOCO_GL naming an unknown or missing backend breaks the import
    mujoco = None
    _MUJOCO_IMPORT_ERROR: Exception | None = _exc
else:
    _MUJOCO_IMPORT_ERROR = None


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 140 else text[:137] + "..."


def _context_class(backend: str):
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    elif backend == "glfw":
        from mujoco.glfw import GLContext
    else:
        raise ValueError(f"not an off-screen backend (use {' or '.join(GL_BACKENDS)})")
    return GLContext


def _probe_subprocess(backend: str) -> str | None:
    """None if ``backend`` creates a context in a fresh interpreter, else the reason (one line)."""
    code = ("import os, sys\nfrom mujoco.{b} import GLContext\nc = GLContext(16, 16)\nc.make_current()\n"
            "c.free()\n").format(b=backend)
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    try:
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return _one_line(exc)
    if r.returncode == 0:
        return None
    lines = [ln for ln in r.stderr.strip().splitlines() if ln.strip()]
    return _one_line(lines[-1]) if lines else f"exit status {r.returncode}"


def _gl_error(requested: str, reason: str) -> ValueError:
    """The error for a failed ``requested`` backend; probes the others in fresh interpreters."""
    tried = [requested] + [b for b in GL_BACKENDS if b != requested]
    reasons = {requested: reason}
    for b in tried[1:]:
        reasons[b] = _probe_subprocess(b)
    works = [b for b in tried[1:] if reasons[b] is None]
    detail = "; ".join(f"{b}: {reasons[b]}" for b in tried if reasons[b] is not None)
    if works:
        return ValueError(f"no off-screen OpenGL with MUJOCO_GL={requested} (tried MUJOCO_GL={', '.join(tried)}; "
                          f"{detail}); MUJOCO_GL={works[0]} works here: set it and run again")
    return ValueError(f"no off-screen OpenGL available (tried MUJOCO_GL={', '.join(tried)}; {detail}); "
                      f"{GL_INSTALL_HINT}")


def open_gl_context(width: int, height: int):
    """A current off-screen GL context of at least width x height pixels: (context, backend)."""
    requested = os.environ.get("MUJOCO_GL", "").strip().lower() or "egl"
    if mujoco is None:
        raise _gl_error(requested, f"cannot import mujoco: {_one_line(_MUJOCO_IMPORT_ERROR)}")
    try:
        ctx = _context_class(requested)(int(width), int(height))
        ctx.make_current()
    except Exception as exc:  # ImportError, RuntimeError, AttributeError, mujoco.FatalError, ...
        raise _gl_error(requested, _one_line(exc)) from None
    return ctx, requested


def check_gl() -> str:
    """The off-screen GL backend this process renders with; ValueError (one line) if none works."""
    ctx, backend = open_gl_context(16, 16)
    ctx.free()
    return backend
