"""The ``rasterjit`` command: render scenes, view meshes, make turntables, describe meshes.

    rasterjit render SCENE.toml -o OUT.png [--width W --height H --shading MODE]
    rasterjit view MESH -o OUT.png [--width W --height H --wireframe [COLOR]]
    rasterjit turntable MESH|SCENE.toml -o OUT.gif|OUT.png [--frames N --quiet]
    rasterjit info MESH
    rasterjit bench [--quick --rounds N --width W --height H --json PATH --no-peer]

Owns argument parsing, progress output and exit codes only; the work is ``rasterjit.io``
(scenes, files) and ``rasterjit.views`` (framing, lighting, turntables). Errors in the user's
input print one line naming the file and key and exit with status 2.
"""
import argparse
import math
import os
import sys
import time

from . import __version__
from .errors import RasterjitError


def _parser():
    parser = argparse.ArgumentParser(
        prog="rasterjit", description="A software rasterizer: render scenes and meshes to images.")
    parser.add_argument("--version", action="version", version=f"rasterjit {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    render = commands.add_parser("render", help="render a scene file (TOML) to an image")
    render.add_argument("scene", help="the scene file (.toml)")
    _output_args(render, "the image to write (.png, .jpg, ...)")
    render.add_argument("--shading", choices=("unlit", "flat", "gouraud", "phong"),
                        help="override every mesh's shading mode")

    view = commands.add_parser("view", help="render a mesh file, framed and lit automatically")
    view.add_argument("mesh", help="an OBJ, PLY, STL or OFF file")
    _output_args(view, "the image to write (.png, .jpg, ...)")
    view.add_argument("--wireframe", nargs="?", const="#000000", metavar="COLOR",
                      help="overlay the edges (default colour black)")

    table = commands.add_parser("turntable", help="an animation around a mesh or a scene")
    table.add_argument("source", help="a mesh file, or a scene file (.toml) to orbit")
    _output_args(table, "the animation to write (.gif, or .png for APNG)")
    table.add_argument("--frames", type=int, default=36, help="frames in one turn (36)")
    table.add_argument("--fps", type=float, default=20.0, help="frames per second (20)")
    table.add_argument("--wireframe", nargs="?", const="#000000", metavar="COLOR")

    info = commands.add_parser("info", help="counts, bounds, attributes and closedness of a mesh")
    info.add_argument("mesh", help="an OBJ, PLY, STL or OFF file")

    bench = commands.add_parser("bench", help="time built-in scenes, against Mesa's llvmpipe "
                                              "when moderngl is installed")
    bench.add_argument("--quick", action="store_true", help="smaller cases, 3 rounds")
    bench.add_argument("--rounds", type=int, help="frames timed per case (median; 7, quick 3)")
    bench.add_argument("--width", type=int, default=1920, help="frame width (1920)")
    bench.add_argument("--height", type=int, default=1080, help="frame height (1080)")
    bench.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    bench.add_argument("--no-peer", action="store_true", help="do not time llvmpipe")
    return parser


def _output_args(command, what):
    command.add_argument("-o", "--output", required=True, help=what)
    command.add_argument("--width", type=int, help="image width in pixels")
    command.add_argument("--height", type=int, help="image height in pixels")
    command.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")


class _UsageError(ValueError):
    pass


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        for name in ("width", "height", "frames", "rounds"):
            value = getattr(args, name, None)
            if value is not None and value < 1:
                raise _UsageError(f"--{name} must be >= 1, got {value}")
        fps = getattr(args, "fps", None)
        if fps is not None and not (math.isfinite(fps) and fps > 0):
            raise _UsageError(f"--fps must be a finite number > 0, got {fps}")
        start = time.perf_counter()
        message = COMMANDS[args.command](args)
    except (RasterjitError, OSError, ValueError) as exc:
        print(f"rasterjit: error: {exc}", file=sys.stderr)
        return 2
    if message and not getattr(args, "quiet", False):
        print(message.format(seconds=time.perf_counter() - start))
    return 0


def _render(args):
    from .io import render_scene, save_image
    image = render_scene(args.scene, width=args.width, height=args.height, shading=args.shading)
    save_image(args.output, image)
    return f"wrote {args.output} ({image.shape[1]}x{image.shape[0]}) in {{seconds:.2f}} s"


def _wire_color(args):
    if args.wireframe is None:
        return None
    from .io.scene import _color
    return _color(args.wireframe, "--wireframe")


def _view(args):
    from . import load_parts, views
    from .io import save_image
    parts = load_parts(args.mesh)
    pipe = views.render_view(parts, args.width or 800, args.height or 600,
                             wireframe=_wire_color(args))
    save_image(args.output, pipe.to_array())
    triangles = sum(mesh.n_faces for mesh, _ in parts)
    return f"wrote {args.output} ({pipe.width}x{pipe.height}, {triangles} triangles) in {{seconds:.2f}} s"


# Bytes a turntable keeps per pixel of each frame until it is written: the RGB frame, its
# Pillow copy and (GIF) the quantized 8-bit copy.
TURNTABLE_BYTES_PER_PIXEL = 7


def _turntable(args):
    from ._validate import check_memory
    frames = _turntable_frames(args)
    images = []
    for i, frame in enumerate(frames):
        if i == 0:                       # its size is known now; nothing else is kept yet
            height, width = frame.shape[:2]
            check_memory(args.frames * width * height * TURNTABLE_BYTES_PER_PIXEL,
                         f"a turntable of {args.frames} frames of {width}x{height} (kept in "
                         f"memory until written, {TURNTABLE_BYTES_PER_PIXEL} bytes a pixel)")
        images.append(frame)
        if not args.quiet:
            _progress(i + 1, args.frames)
    _save_animation(args.output, images, args.fps)
    return f"wrote {args.output} ({len(images)} frames) in {{seconds:.2f}} s"


def _turntable_frames(args):
    if args.source.endswith(".toml"):
        return _scene_orbit(args)
    from . import load_parts, views
    return views.turntable(load_parts(args.source), args.frames, width=args.width or 480,
                           height=args.height or 360, wireframe=_wire_color(args))


def _scene_orbit(args):
    """Frames of a scene with its camera orbiting the target about the up axis."""
    import numpy as np
    from . import transforms
    from .io import load_scene, render_scene, to_uint8
    scene = load_scene(args.source)
    camera = scene["camera"]
    if camera["view"] is not None:
        raise _UsageError(f"{args.source}: camera.view is a raw matrix; a turntable needs eye/target")
    target = np.array(camera["target"])
    offset = np.array(camera["eye"]) - target
    for i in range(args.frames):
        turn = transforms.rotate(360.0 * i / args.frames, camera["up"])[:3, :3]
        camera["eye"] = (target + turn @ offset).tolist()
        yield to_uint8(render_scene(scene, width=args.width, height=args.height))


def _progress(done, total, width=30):
    filled = width * done // total
    sys.stderr.write(f"\rturntable [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _save_animation(path, images, fps):
    from PIL import Image
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".gif", ".png", ".apng"):
        raise _UsageError(f"{path}: a turntable is written as .gif or .png (APNG)")
    frames = [Image.fromarray(image) for image in images]
    options = {"save_all": True, "append_images": frames[1:], "duration": max(1, round(1000 / fps)),
               "loop": 0}
    if ext == ".gif":
        frames = [frame.quantize(256, dither=Image.Dither.NONE) for frame in frames]
        options["append_images"] = frames[1:]
    else:
        options["format"] = "PNG"
    frames[0].save(path, **options)


def _info(args):
    from . import load_mesh, views
    info = views.mesh_info(load_mesh(args.mesh))
    lines = [f"{args.mesh}",
             f"  vertices   {info['vertices']}", f"  triangles  {info['triangles']}",
             "  attributes " + (", ".join(name for name in ("normals", "uvs") if info[name])
                                + (f", colors ({info['colors']} channels)" if info["colors"] else "")
                                or "none")]
    if "bounds" in info:
        lo, hi = info["bounds"]
        lines.append("  bounds     " + " .. ".join("(" + ", ".join(f"{c:.6g}" for c in b) + ")"
                                                  for b in (lo, hi)))
    if "closed" in info:
        lines.append(f"  closed     {'yes' if info['closed'] else 'no'} "
                     f"({info['boundary_edges']} boundary, {info['non_manifold_edges']} "
                     f"non-manifold edges)")
        lines.append(f"  volume     {info['signed_volume']:.6g}"
                     + ("  (negative: faces wind clockwise seen from outside)"
                        if info["signed_volume"] < 0 else ""))
    print("\n".join(lines))
    return None


def _bench(args):
    from . import bench, glpeer
    reason = "--no-peer" if args.no_peer else glpeer.available()
    note = glpeer.renderer() if reason is None else f"llvmpipe not timed: {reason}"
    rounds = args.rounds or bench.default_rounds(args.quick)
    rows = bench.run(args.quick, args.width, args.height, rounds, peer=reason is None)
    print(bench.report(rows, note, args.json, width=args.width, height=args.height,
                       rounds=rounds, quick=args.quick))
    return None


COMMANDS = {"render": _render, "view": _view, "turntable": _turntable, "info": _info,
            "bench": _bench}


if __name__ == "__main__":
    sys.exit(main())
