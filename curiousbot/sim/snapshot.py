"""Write a rendered view to image files: what `curiousbot render` produces.

Files: `rgb.png`, `depth.png` (colour-mapped, near = warm), `depth.npy` (float32 metres),
`segmentation.png` (one colour per segment, black for none), `segments.json` (id -> label,
name), `overview.png` (the room from a corner, for humans), and with `render_first_view`
also `scene.json` (the concrete scene the seed drew) and `gt.json` (its true object graph).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from PIL import Image

from curiousbot.graph.io import save_graph
from curiousbot.outputs import atomic_open, write_text
from curiousbot.sim.world import FRONT_CAMERA, OVERVIEW_CAMERA, RenderedView, SimWorld

VIEW_FILES = ("rgb.png", "depth.png", "depth.npy", "segmentation.png", "segments.json")
FIRST_VIEW_FILES = (*VIEW_FILES, "overview.png", "scene.json", "gt.json")
"""What `write_view` and `render_first_view` write (every file atomically)."""

# Anchor colours of a perceptual colour map (dark blue -> cyan -> yellow -> red); matplotlib
# is not a dependency and five anchors interpolated linearly are enough for a preview.
_ANCHORS = np.array(
    [[48, 18, 59], [40, 150, 230], [60, 230, 120], [250, 200, 40], [180, 20, 10]], dtype=np.float64
)


def colorize_depth(depth_m: np.ndarray, max_m: float | None = None) -> np.ndarray:
    """uint8 HxWx3 preview of a depth image: near is red, far is blue, invalid is black."""
    valid = depth_m > 0
    top = max_m or (float(depth_m[valid].max()) if valid.any() else 1.0)
    low = float(depth_m[valid].min()) if valid.any() else 0.0
    scaled = np.clip((depth_m - low) / max(top - low, 1e-6), 0.0, 1.0)
    position = (1.0 - scaled) * (len(_ANCHORS) - 1)  # near -> last anchor (red)
    index = np.minimum(position.astype(int), len(_ANCHORS) - 2)
    frac = (position - index)[..., None]
    rgb = _ANCHORS[index] * (1.0 - frac) + _ANCHORS[index + 1] * frac
    rgb[~valid] = 0.0
    return rgb.astype(np.uint8)


def colorize_segmentation(segmentation: np.ndarray) -> np.ndarray:
    """uint8 HxWx3: a fixed bright colour per segment id (golden-ratio hues), black for -1."""
    ids = segmentation.astype(np.int64)
    hue = (ids * 0.618033988749895) % 1.0
    h6 = hue * 6.0
    k = np.stack([(5.0 + h6) % 6.0, (3.0 + h6) % 6.0, (1.0 + h6) % 6.0], axis=-1)
    rgb = 1.0 - 0.8 * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)  # HSV with s=0.8, v=1
    rgb[ids < 0] = 0.0
    return (rgb * 255).astype(np.uint8)


def save_png(rgb: np.ndarray, path: Path) -> Path:
    """Write an image as PNG atomically (`curiousbot.outputs`)."""
    with atomic_open(path, "wb") as handle:
        Image.fromarray(rgb).save(handle, format="PNG")
    return path


def write_view(view: RenderedView, out_dir: Path) -> list[Path]:
    """Save one rendered view as the files listed in the module docstring."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / name for name in VIEW_FILES[:4]]
    save_png(view.rgb, paths[0])
    save_png(colorize_depth(view.depth_m), paths[1])
    with atomic_open(paths[2], "wb") as handle:
        np.save(handle, view.depth_m.astype(np.float32))
    save_png(colorize_segmentation(view.segmentation), paths[3])
    visible = sorted(int(i) for i in np.unique(view.segmentation) if i >= 0)
    segments = {
        "segments": {
            str(i): {"label": view.segment_labels[i], "name": view.segment_names[i]}
            for i in sorted(view.segment_labels)
        },
        "visible": visible,
    }
    paths.append(write_text(out_dir / "segments.json", json.dumps(segments, indent=1) + "\n"))
    return paths


def render_first_view(
    world: SimWorld, out_dir: Path, width: int = 640, height: int = 480
) -> list[Path]:
    """The robot's first front-camera view (and a room overview) written to `out_dir`.

    Both views are rendered before the first file is written: a failure leaves the
    files of an earlier run as they were."""
    front = world.render(FRONT_CAMERA, width, height)
    overview = world.render(OVERVIEW_CAMERA, width, height)
    paths = write_view(front, out_dir)
    paths.append(save_png(overview.rgb, out_dir / "overview.png"))
    paths.append(write_text(out_dir / "scene.json", world.scene.model_dump_json(indent=1) + "\n"))
    paths.append(save_graph(world.ground_truth(), out_dir / "gt.json"))
    return paths
