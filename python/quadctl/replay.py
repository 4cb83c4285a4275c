"""The Go1 in 3D from a quadctl LCM log: python -m quadctl replay LOG --video run.mp4 [--png-every S].

Renders the logged run with MuJoCo's offscreen renderer (the `mujoco` wheel, headless: EGL with
Mesa's llvmpipe by default, MUJOCO_GL) and encodes it with imageio-ffmpeg's ffmpeg: the robot at
the logged base pose (ground truth in simulation, the estimate on the robot, else the controller's
x, y, yaw) with its 12 logged joint angles; the reference path (p_d) and the footprints (each
touchdown's foot position, from the logged contact flags and the model's kinematics) on the floor;
the feet's desired positions (x_d) as small spheres; a camera that follows the trunk; time and
mode in the corner. --png-every S writes stills instead of (or beside) the video. docs/replay.md.
Bad input exits 2 with a one-line message.
"""
from __future__ import annotations

import argparse
import math
import os
import pathlib
import sys
import time

import numpy as np

from . import arg_types, input_files, safe_output
from .progress import Progress
from .replay_plan import POSE_SOURCES, POSE_TEXT, ReplayError, choose_pose, frame_times, load, plan
from .replay_render import SCENE, Model, Renderer, render_frames

# ---- the tool ------------------------------------------------------------------------------------

def parse_size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ReplayError(f"--size '{text}': expected WIDTHxHEIGHT, e.g. 640x480") from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096) or w % 2 or h % 2:
        raise ReplayError(f"--size '{text}': width and height must be even and within 16 to 4096 "
                          "(the H.264 encoder needs even sizes)")
    return w, h


def _positive(name, value):
    if not (value > 0 and math.isfinite(value)):
        raise ReplayError(f"{name} {value}: must be a finite number > 0")


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl replay", description=__doc__.split("\n\n")[0])
    p.add_argument("log", type=arg_types.file_name, help="LCM log of quadctl sim, emulate-go1 or go1-low (--log)")
    p.add_argument("--video", type=arg_types.file_name, default=None,
                   help="the MP4 file to write (H.264; a device or FIFO gets the finished file)")
    p.add_argument("--png-every", type=float, default=None, metavar="S",
                   help="write a PNG still every S seconds of log time into --png-dir")
    p.add_argument("--png-dir", type=arg_types.file_name, default=pathlib.Path("replay_png"),
                   help="folder of the stills (default: replay_png)")
    p.add_argument("--start", type=float, default=None, help="log time to start at [s] (default: the log's start)")
    p.add_argument("--end", type=float, default=None, help="log time to end at [s] (default: the log's end)")
    p.add_argument("--speed", type=float, default=1.0, help="playback speed factor (default 1: real time)")
    p.add_argument("--fps", type=float, default=25.0, help="video frames per second (default 25)")
    p.add_argument("--size", default="640x480", help="WIDTHxHEIGHT of the frames (default 640x480)")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1),
                   help="render processes, each with its own renderer (default min(2, CPUs))")
    p.add_argument("--samples", type=int, default=0, metavar="N",
                   help="multisampling anti-aliasing samples (default 0; 4 smooths the edges at 3x the "
                        "time in software OpenGL)")
    p.add_argument("--pose", default=None, metavar="SOURCE",
                   help="base pose: truth, estimate or controller (default: truth if the log has it, "
                        "else the estimate, else the controller's)")
    p.add_argument("--config", type=arg_types.file_name, default=None,
                   help="run configuration for --pose controller (default models/go1/quadctl.yaml)")
    p.add_argument("--instance", type=int, default=None, metavar="ID",
                   help="the controller to replay, when the log holds several")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    try:
        return _run(args)
    except ImportError as exc:  # mujoco or imageio-ffmpeg missing
        print(f"error: {exc}: the replay needs the mujoco and imageio-ffmpeg wheels of pyproject.toml "
              "(tools/setup.sh installs them)", file=sys.stderr)
        return 2
    except (OSError, ValueError) as exc:  # ReplayError, MixedInstancesError, FileNotFoundError, OutputError
        text = getattr(exc, "strerror", None) and f"{exc.filename}: {exc.strerror}" or exc
        print(f"error: {input_files.one_line(text)}", file=sys.stderr)
        return 2


def _run(args) -> int:
    if args.video is None and args.png_every is None:
        raise ReplayError("nothing to write: give --video FILE and/or --png-every S")
    width, height = parse_size(args.size)
    for name, value in (("--speed", args.speed), ("--fps", args.fps)):
        _positive(name, value)
    if args.png_every is not None:
        _positive("--png-every", args.png_every)
    if not 0 <= args.samples <= 16:
        raise ReplayError(f"--samples {args.samples}: expected 0 to 16")
    if args.workers < 1:
        raise ReplayError(f"--workers {args.workers}: must be >= 1")
    if args.video is not None and args.video.suffix.lower() != ".mp4":
        raise ReplayError(f"--video {args.video}: the file must end in .mp4")
    if args.pose is not None and args.pose not in POSE_SOURCES:
        raise ReplayError(f"--pose {input_files.brief(args.pose)}: expected one of {', '.join(POSE_SOURCES)}")
    _check_files(args)
    started = time.monotonic()
    log = load(args.log, args.instance)
    t_log0 = max(log["controller"]["t"][0], log["robot"]["t"][0])
    t_log1 = min(log["controller"]["t"][-1], log["robot"]["t"][-1])
    t0 = t_log0 if args.start is None else args.start
    t1 = t_log1 if args.end is None else args.end
    if not (t0 < t1):
        raise ReplayError(f"--start {t0:g} must be before --end {t1:g}")
    if t0 < t_log0 - 1e-9 or t1 > t_log1 + 1e-9:
        raise ReplayError(f"--start {t0:g} .. --end {t1:g} is outside the log's {t_log0:g} .. {t_log1:g} s")
    source = choose_pose(log, args.pose)
    print(f"replay: {args.log}, {t0:g} to {t1:g} s; pose: {POSE_TEXT[source]}")
    try:
        model = Model(width, height, args.samples)
    except Exception as exc:  # the wheel is missing or cannot load the scene
        raise ReplayError(f"cannot load {SCENE} with mujoco: {exc}") from None
    if args.video is not None:
        _video(args, log, model, source, frame_times(t0, t1, args.fps, args.speed), width, height, started)
    if args.png_every is not None:
        _stills(args, log, model, source, np.arange(t0, t1 + 1e-9, args.png_every), width, height)
    return 0


def _still_path(png_dir, t):
    return png_dir / f"replay_{t:08.3f}.png"


def _check_files(args):
    """The outputs before the work (safe_output: a folder or a socket refused; a device or FIFO
    written in place, the video's finished file copied into it), none of them the log or the
    configuration; the configuration read (input_files' limit) when the pose needs it."""
    named = [("LOG", args.log), ("--config", args.config)]
    if args.video is not None:
        args.video.parent.mkdir(parents=True, exist_ok=True)
        safe_output.check_output(args.video, "--video")
        named.append(("--video", args.video))
    if args.png_every is not None and args.png_dir.exists() and not args.png_dir.is_dir():
        raise ReplayError(f"--png-dir {args.png_dir} exists and is not a folder")
    safe_output.check_distinct(named)  # (each still is checked against the log when it is written)
    if args.config is not None:
        from . import robot_config
        robot_config.load(args.config)


def _video(args, log, model, source, times, width, height, started):
    import imageio_ffmpeg
    plan_ = plan(log, model, times, source, args.config)
    args.video.parent.mkdir(parents=True, exist_ok=True)
    n = len(times)
    workers = min(args.workers, n)
    progress = Progress(n, "rendering", enabled=not args.quiet)
    t_render = time.monotonic()
    # Encoded into a temporary file (MP4 is written with seeks), which becomes the video only when
    # complete: renamed over a file, copied into a device or FIFO; an error or Ctrl-C leaves no half
    # video and never unlinks what --video named.
    with safe_output.writing(args.video, "--video") as tmp:
        writer = imageio_ffmpeg.write_frames(str(tmp), (width, height), fps=args.fps, codec="libx264",
                                             pix_fmt_out="yuv420p", quality=7, macro_block_size=2,
                                             output_params=["-preset", "veryfast"])
        writer.send(None)
        try:
            for k, img in enumerate(render_frames(plan_, width, height, workers, args.samples)):
                writer.send(np.ascontiguousarray(img))
                progress.update(k + 1)
        finally:
            progress.close()
            writer.close()
    took = time.monotonic() - t_render
    print(f"video: {args.video}, {n} frames {width}x{height} at {args.fps:g} fps ({n / args.fps:.2f} s, "
          f"speed {args.speed:g}); rendered in {took:.1f} s with {workers} worker(s): {n / took:.2f} frames/s, "
          f"{took / n:.3f} s/frame; {time.monotonic() - started:.1f} s in all")


def _stills(args, log, model, source, times, width, height):
    plan_ = plan(log, model, times, source, args.config)
    args.png_dir.mkdir(parents=True, exist_ok=True)
    from matplotlib import image as mpimg
    started = time.monotonic()
    r = Renderer(width, height, samples=args.samples)
    written = []
    log_file = safe_output.identity(args.log)
    try:
        for k, t in enumerate(times):
            path = _still_path(args.png_dir, t)
            if safe_output.identity(path) == log_file:
                raise safe_output.OutputError(f"the still {path} and LOG {args.log} name the same file")
            with safe_output.writing(path, "--png-dir") as tmp:
                mpimg.imsave(tmp, r.render(plan_, k), format="png")
            written.append(path)
    finally:
        r.close()
    print(f"stills: {len(written)} PNG files {width}x{height} in {args.png_dir} (every {args.png_every:g} s), "
          f"rendered in {time.monotonic() - started:.1f} s")
