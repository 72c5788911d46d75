"""Off-screen MP4 rendering of a logged run with MuJoCo's Renderer (EGL or OSMesa).

Set ``MUJOCO_GL`` before MuJoCo is first imported: :func:`select_gl_backend` does that (default
``egl``; Debian packages libegl1 + libegl-mesa0 + libgl1-mesa-dri, or libosmesa6 for
``osmesa``). :func:`gl_available` tells whether a context can be made (tests skip otherwise).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["select_gl_backend", "gl_available", "render_mp4"]


def select_gl_backend(default: str = "egl") -> str:
    """Set MUJOCO_GL (unless the user set it) and return it; call before importing mujoco."""
    return os.environ.setdefault("MUJOCO_GL", default)


def gl_available() -> tuple[bool, str]:
    """(True, "") if an off-screen GL context can be created, else (False, reason)."""
    select_gl_backend()
    try:
        import mujoco

        m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>")
        with mujoco.Renderer(m, 16, 16) as r:
            r.update_scene(mujoco.MjData(m))
            r.render()
        return True, ""
    except Exception as e:  # noqa: BLE001 - any GL failure means "no backend"
        return False, f"no off-screen GL backend (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {e}"


def render_mp4(m: Any, qpos: np.ndarray, path: str | Path, *, fps: int = 30, width: int = 640,
               height: int = 480, body: str = "base", distance_m: float = 2.6) -> Path:
    """Render the poses ``qpos`` (n_frames, nq) to an H.264 MP4 at ``fps``; camera tracks ``body``.

    Returns the path. Uses imageio with the ffmpeg binary of imageio-ffmpeg.
    """
    select_gl_backend()
    import imageio.v2 as imageio
    import mujoco

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    cam.distance = distance_m
    cam.azimuth = 135.0
    cam.elevation = -15.0
    with mujoco.Renderer(m, height, width) as r, imageio.get_writer(
        str(path), fps=fps, codec="libx264", quality=7, macro_block_size=8, ffmpeg_log_level="error"
    ) as w:
        for q in qpos:
            d.qpos[:] = q
            mujoco.mj_forward(m, d)
            r.update_scene(d, camera=cam)
            w.append_data(r.render())
    return path
