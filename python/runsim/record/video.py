"""Off-screen MP4s of logged runs with MuJoCo's Renderer (EGL or OSMesa), drawn from log.npz only.

Set ``MUJOCO_GL`` before MuJoCo is first imported: :func:`select_gl_backend` does that (default
``egl``; Debian packages libegl1 + libegl-mesa0 + libgl1-mesa-dri, or libosmesa6 for
``osmesa``). :func:`gl_available` tells whether a context can be made (tests skip otherwise).

What a video shows (:func:`render_log`):

* **exact timing**: frame i is the logged state at tick round(i / (fps dt)) and the MP4 is
  encoded at ``fps``; with an fps that divides the control rate (25 or 50 at 1 kHz, the
  default 25) every frame is exactly 1 / fps apart, so an MP4 of a T s run has T fps frames and
  plays for T s;
* **a side-tracking camera**: looking at the robot's left side (azimuth 90 deg), its point of
  interest following the measured CoM's x, smoothed over ``SMOOTH_S`` so that the gait's bounce
  does not shake the picture (``camera="chase"``: from behind-left, as before);
* **overlays like the thesis's figures**: the planned footsteps of the preview (discs on the
  floor, blue = left foot, red = right foot, footstep 1 opaque), the CoM reference (green
  sphere and its path over the last ``TRAIL_S``) and the measured CoM (orange sphere), drawn as
  user geoms of the scene (``mjv_initGeom``);
* **speed**: 640 x 360, no shadows, reflections or multisampling (llvmpipe renders a frame in
  ~20 ms without them, ~200 ms with), 12-slice capsules, encoded by ffmpeg's libx264
  ``ultrafast`` (CRF 23).

The CLI renders in a second process (:func:`start_render`, ``python -m runsim.record.video``)
while the main process writes results and plots; a stop (SIGINT/SIGTERM) ends the MP4 at the
last frame drawn.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np

__all__ = ["VideoSettings", "select_gl_backend", "gl_available", "frame_ticks", "render_log", "render_snapshots", "render_mp4",
           "start_render", "finish_render", "main"]

#: The camera's point of interest follows the CoM's x averaged over this window, s.
SMOOTH_S = 1.0
#: The CoM reference's path is drawn over this past window, s.
TRAIL_S = 1.0
_LEFT_RGBA = np.array([0.2, 0.45, 0.95, 0.75], dtype=np.float32)
_RIGHT_RGBA = np.array([0.95, 0.3, 0.25, 0.75], dtype=np.float32)
_REF_RGBA = np.array([0.1, 0.8, 0.2, 1.0], dtype=np.float32)
_COM_RGBA = np.array([1.0, 0.6, 0.0, 1.0], dtype=np.float32)


@dataclasses.dataclass(frozen=True)
class VideoSettings:
    """How a run is filmed (module docstring)."""

    fps: int = 25
    width: int = 640
    height: int = 360
    camera: str = "side"  # side | chase
    distance_m: float = 3.0
    elevation_deg: float = -18.0
    overlays: bool = True
    shadows: bool = False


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


def frame_ticks(rows: int, dt_s: float, fps: float) -> np.ndarray:
    """Log rows of the frames of a ``rows``-tick log: frame i at t_i = i / fps, row round(t_i / dt).

    Frames cover [0, rows dt): a run of T s gives floor(T fps) frames (+1 if T fps is not whole).
    """
    step = 1.0 / (fps * dt_s)
    n = int(math.ceil(rows / step - 1e-9))
    ticks = np.rint(np.arange(n) * step).astype(np.int64)
    return ticks[ticks < rows]


def _smooth(x: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average (edges: the mean of what is there)."""
    if window <= 1 or x.size == 0:
        return x.copy()
    c = np.concatenate(([0.0], np.cumsum(x)))
    i = np.arange(x.size)
    lo = np.clip(i - window // 2, 0, x.size)
    hi = np.clip(i + window // 2 + 1, 0, x.size)
    return (c[hi] - c[lo]) / (hi - lo)


def _tracks(data: dict[str, np.ndarray], attrs: dict[str, Any]) -> dict[str, Any]:
    """What the overlays need, from the channels of either log kind (robot run, stand/push/swing)."""
    com = data.get("com_pos", data.get("com"))
    ref = data.get("ref_com_pos", data.get("com_ref"))
    out: dict[str, Any] = {"com": com, "com_ref": ref, "footsteps": None}
    if "footstep_target" in data and "stance_foot" in data and attrs.get("gait", "running") == "running":
        n = int(attrs["n_preview"])
        ft = data["footstep_target"]
        out["footsteps"] = np.stack([ft[:, :n], ft[:, n:2 * n]], axis=-1)  # (rows, n, 2)
        out["stance_foot"] = data["stance_foot"][:, 0]
    return out


class _Overlay:
    """Appends the overlay geoms of one frame to a scene."""

    def __init__(self, mujoco: Any, scene: Any) -> None:
        self.mj = mujoco
        self.scn = scene
        self.eye = np.eye(3).reshape(-1)
        self.size = np.zeros(3)
        self.pos = np.zeros(3)

    def _geom(self) -> Any:
        if self.scn.ngeom >= self.scn.maxgeom:
            return None
        g = self.scn.geoms[self.scn.ngeom]
        self.scn.ngeom += 1
        return g

    def sphere(self, p: np.ndarray, r: float, rgba: np.ndarray) -> None:
        g = self._geom()
        if g is not None:
            self.size[:] = r
            self.mj.mjv_initGeom(g, self.mj.mjtGeom.mjGEOM_SPHERE, self.size, np.asarray(p, dtype=float), self.eye, rgba)

    def disc(self, x: float, y: float, r: float, rgba: np.ndarray) -> None:
        g = self._geom()
        if g is not None:
            self.size[:] = (r, r, 0.002)
            self.pos[:] = (x, y, 0.003)
            self.mj.mjv_initGeom(g, self.mj.mjtGeom.mjGEOM_CYLINDER, self.size, self.pos, self.eye, rgba)

    def line(self, a: np.ndarray, b: np.ndarray, rgba: np.ndarray, width: float = 3.0) -> None:
        g = self._geom()
        if g is not None:
            self.size[:] = 0.0
            self.mj.mjv_initGeom(g, self.mj.mjtGeom.mjGEOM_LINE, self.size, self.pos, self.eye, rgba)
            self.mj.mjv_connector(g, self.mj.mjtGeom.mjGEOM_LINE, width, np.asarray(a, dtype=float),
                                  np.asarray(b, dtype=float))


def render_log(log_path: str | Path, mp4_path: str | Path, settings: VideoSettings = VideoSettings(),
               model: str = "kangaroo", *, desc: str = "video") -> dict[str, Any]:
    """Render the run of ``log_path`` (its ``qpos`` channel) to an H.264 MP4 (module docstring).

    Polls :func:`runsim.record.interrupt.poll` after every frame: a stop ends the MP4 there.
    Returns {"path", "frames", "fps", "duration_s", "interrupted"}.
    """
    select_gl_backend()
    import imageio.v2 as imageio
    import mujoco

    from runsim.record import interrupt, progress
    from runsim.record.log import load_log
    from runsim.sim import robot

    data, schema = load_log(log_path)
    attrs = schema.get("attrs", {})
    if "qpos" not in data:
        from runsim.config.base import ConfigError

        raise ConfigError(f"{log_path}: no qpos channel: a {attrs.get('kind', '?')} log cannot be filmed")
    dt = float(attrs["dt_s"])
    qpos = data["qpos"]
    ticks = frame_ticks(qpos.shape[0], dt, settings.fps)
    tr = _tracks(data, attrs)
    m = robot.load_model(model)
    m.vis.quality.offsamples = 0
    m.vis.quality.numslices, m.vis.quality.numstacks = 12, 6  # capsules and spheres: fewer triangles
    # without shadows and reflections the floor needs more light to be seen
    m.vis.headlight.ambient[:] = 0.35
    m.vis.headlight.diffuse[:] = 0.6
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance = settings.distance_m
    cam.elevation = settings.elevation_deg
    cam.azimuth = 90.0 if settings.camera == "side" else 135.0
    com = tr["com"] if tr["com"] is not None else qpos[:, 0:3]
    look_x = _smooth(com[:, 0], int(round(SMOOTH_S / dt)))
    look_y = _smooth(com[:, 1], int(round(SMOOTH_S / dt)))
    trail = max(1, int(round(TRAIL_S / dt)))
    trail_step = max(1, int(round(0.05 / dt)))  # 20 segments per trail: a smooth enough line, few geoms
    path = Path(mp4_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    flags = mujoco.mjtRndFlag
    written = 0
    with mujoco.Renderer(m, settings.height, settings.width) as r, imageio.get_writer(
        str(path), fps=settings.fps, codec="libx264", quality=7, macro_block_size=8, ffmpeg_log_level="error",
        output_params=["-preset", "ultrafast", "-crf", "23"],
    ) as w, progress.track(len(ticks), desc, unit="frames"):
        ov = _Overlay(mujoco, r.scene)
        for i, k in enumerate(ticks):
            d.qpos[:] = qpos[k]
            mujoco.mj_kinematics(m, d)
            cam.lookat[:] = (look_x[k], look_y[k] if settings.camera != "side" else 0.5 * look_y[k], 0.55)
            r.update_scene(d, camera=cam)
            r.scene.flags[flags.mjRND_SHADOW] = settings.shadows
            r.scene.flags[flags.mjRND_REFLECTION] = settings.shadows
            if settings.overlays:
                if tr["footsteps"] is not None:
                    first = int(round(tr["stance_foot"][k]))
                    for j, (x, y) in enumerate(tr["footsteps"][k]):
                        if not (np.isfinite(x) and np.isfinite(y)):
                            continue  # walking plans fewer footsteps than the preview (NaN)
                        rgba = _LEFT_RGBA if (first + j) % 2 == 0 else _RIGHT_RGBA
                        ov.disc(x, y, 0.045 if j == 0 else 0.035, rgba if j == 0 else rgba * [1, 1, 1, 0.55])
                if tr["com_ref"] is not None:
                    ref = tr["com_ref"]
                    ov.sphere(ref[k], 0.03, _REF_RGBA)
                    pts = np.arange(max(0, k - trail), k + 1, trail_step)
                    for a, b in zip(pts[:-1], pts[1:]):
                        ov.line(ref[a], ref[b], _REF_RGBA)
                ov.sphere(com[k], 0.025, _COM_RGBA)
            w.append_data(r.render())
            written = i + 1
            if interrupt.poll(written):
                break
    return {"path": str(path), "frames": written, "fps": settings.fps, "duration_s": written / settings.fps,
            "interrupted": written < len(ticks)}


def render_snapshots(log_path: str | Path, png_path: str | Path, *, count: int = 8, model: str = "kangaroo",
                     width: int = 360, height: int = 420, title: str = "") -> Path:
    """A time series of snapshots like the thesis's Fig. 7.10: ``count`` side views at evenly
    spaced times of the run, each labelled with its time, gait and commanded speed, in one PNG.
    The camera looks at the robot from the side (azimuth 90 deg) at each snapshot's CoM."""
    select_gl_backend()
    import mujoco

    from runsim.plots import pointmass as plots
    from runsim.record.log import load_log
    from runsim.sim import robot

    data, schema = load_log(log_path)
    attrs = schema.get("attrs", {})
    qpos = data["qpos"]
    rows = qpos.shape[0]
    dt = float(attrs["dt_s"])
    ticks = np.unique(np.rint(np.linspace(0, rows - 1, count)).astype(int))
    com = data.get("com_pos", qpos[:, 0:3])
    gait = data["gait"][:, 0] if "gait" in data else np.zeros(rows)
    names = ("running", "hopping", "walking", "standing")
    m = robot.load_model(model)
    m.vis.quality.offsamples = 0
    m.vis.headlight.ambient[:] = 0.35
    m.vis.headlight.diffuse[:] = 0.6
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.elevation, cam.azimuth = 2.8, -8.0, 90.0
    images = []
    with mujoco.Renderer(m, height, width) as r:
        for k in ticks:
            d.qpos[:] = qpos[k]
            mujoco.mj_kinematics(m, d)
            cam.lookat[:] = (com[k, 0], com[k, 1], 0.62)
            r.update_scene(d, camera=cam)
            r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
            images.append(r.render().copy())
    plt = plots._plt()
    fig, axes = plt.subplots(1, len(images), figsize=(1.6 * len(images), 2.6))
    for ax, img, k in zip(np.atleast_1d(axes), images, ticks):
        ax.imshow(img)
        ax.set_axis_off()
        v = data["v_cmd"][k, 0] if "v_cmd" in data else float("nan")
        ax.set_title(f"t = {k * dt:.1f} s\n{names[int(round(gait[k]))]}, v = {v:.2f} m/s", fontsize=7)
    fig.suptitle(f"{title} snapshots".strip(), fontsize=9)
    return plots._save(fig, Path(png_path))


def render_mp4(m: Any, qpos: np.ndarray, path: str | Path, *, fps: int = 25, width: int = 640,
               height: int = 360, body: str = "base", distance_m: float = 2.6) -> Path:
    """Render the poses ``qpos`` (n_frames, nq), already sampled at ``fps``, to an MP4; the camera
    tracks ``body``. For logs use :func:`render_log` (exact timing, overlays). Returns the path."""
    select_gl_backend()
    import imageio.v2 as imageio
    import mujoco

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    m.vis.quality.offsamples = 0
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    cam.distance = distance_m
    cam.azimuth = 135.0
    cam.elevation = -15.0
    with mujoco.Renderer(m, height, width) as r, imageio.get_writer(
        str(path), fps=fps, codec="libx264", quality=7, macro_block_size=8, ffmpeg_log_level="error",
        output_params=["-preset", "ultrafast", "-crf", "23"],
    ) as w:
        for q in qpos:
            d.qpos[:] = q
            mujoco.mj_kinematics(m, d)
            r.update_scene(d, camera=cam)
            r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
            w.append_data(r.render())
    return path


def start_render(log_path: str | Path, mp4_path: str | Path, settings: VideoSettings = VideoSettings(),
                 model: str = "kangaroo", *, quiet: bool | None = None) -> subprocess.Popen:
    """Render ``log_path`` in a second process (``python -m runsim.record.video``); returns it.

    Its progress bar and errors go to this process's stderr; :func:`finish_render` waits for it.
    """
    from runsim.record import progress

    quiet = not progress.enabled() if quiet is None else quiet
    cmd = [sys.executable, "-m", "runsim.record.video", str(log_path), str(mp4_path), "--fps", str(settings.fps),
           "--width", str(settings.width), "--height", str(settings.height), "--camera", settings.camera,
           "--model", model] + (["-q"] if quiet else []) + ([] if settings.overlays else ["--no-overlays"])
    env = dict(os.environ)
    # the child imports this very runsim (a source tree on sys.path wins over an installed copy)
    pkg_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join([pkg_root, *([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])])
    select_gl_backend()
    env.setdefault("MUJOCO_GL", os.environ["MUJOCO_GL"])
    return subprocess.Popen(cmd, env=env)


def finish_render(proc: subprocess.Popen) -> int:
    """Wait for a :func:`start_render` process; on a pending stop, ask it to stop (SIGTERM) first.

    Returns its exit status (0: the MP4 is complete; 128 + n: stopped by signal n, the MP4
    ends at the last frame drawn).
    """
    from runsim.record import interrupt

    while True:
        if interrupt.stop_requested() and proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
        try:
            return proc.wait(timeout=0.2)
        except subprocess.TimeoutExpired:
            continue


def collect_render(proc: subprocess.Popen, mp4: Path, files: dict) -> None:
    """Wait for a :func:`start_render` process (:func:`finish_render`) and file its MP4 under
    ``files["video"]`` when it is complete; a failed render is a ConfigError naming the file (a
    render stopped by a signal leaves the partial MP4 unfiled)."""
    code = finish_render(proc)
    if code == 0:
        files["video"] = str(mp4)
    elif code < 128:
        from runsim.config.base import ConfigError

        raise ConfigError(f"--video: rendering {mp4} failed (exit {code}; the message above says why)")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m runsim.record.video LOG MP4``: the rendering process of :func:`start_render`."""
    p = argparse.ArgumentParser(prog="runsim-video", description="Render a runsim log.npz to an MP4.")
    p.add_argument("log")
    p.add_argument("mp4")
    p.add_argument("--fps", type=int, default=VideoSettings.fps)
    p.add_argument("--width", type=int, default=VideoSettings.width)
    p.add_argument("--height", type=int, default=VideoSettings.height)
    p.add_argument("--camera", choices=("side", "chase"), default=VideoSettings.camera)
    p.add_argument("--model", default="kangaroo")
    p.add_argument("--no-overlays", action="store_true")
    p.add_argument("-q", "--quiet", action="store_true")
    args = p.parse_args(argv)
    from runsim.config.base import ConfigError
    from runsim.record import interrupt, progress

    progress.set_enabled(not args.quiet)
    settings = VideoSettings(fps=args.fps, width=args.width, height=args.height, camera=args.camera,
                             overlays=not args.no_overlays)
    with interrupt.catch_signals():
        try:
            render_log(args.log, args.mp4, settings, args.model)
        except ConfigError as exc:
            print(f"runsim: error: video: {exc}", file=sys.stderr)
            return 2
        except interrupt.Interrupted as exc:
            return 128 + exc.signum
        if interrupt.stop_requested():
            return interrupt.exit_status()
    return 0


if __name__ == "__main__":
    sys.exit(main())
