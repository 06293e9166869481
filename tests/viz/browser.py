"""Open a page in a real headless browser (Debian's chromium) and see what a person sees.

`open_page(path)` loads a local HTML file once for its DOM (`--dump-dom`) and once for a
screenshot (`--screenshot`), with the browser's log on stderr: every console message
(an error, a failed resource load) shows there as a `CONSOLE` line. Our report pages run
no script, so any console message at all is a fault.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--enable-logging=stderr",
    "--v=0",
)


@dataclass(frozen=True)
class Page:
    dom: str
    screenshot: np.ndarray  # HxWx3 uint8
    console: list[str]  # the browser's console messages


def require_browser() -> None:
    if not Path(CHROMIUM).is_file():
        pytest.skip("chromium is not installed (scripts/setup.sh installs it)")


def _run(args: list[str], profile: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def open_page(path: Path, width: int = 1280, height: int = 2000) -> Page:
    """Load `path` in chromium: its DOM after loading, a screenshot, the console lines."""
    require_browser()
    url = Path(path).resolve().as_uri()
    with tempfile.TemporaryDirectory(prefix="curiousbot-chromium-") as temp:
        profile = Path(temp) / "profile"
        shot = Path(temp) / "shot.png"
        dom = _run(["--dump-dom", url], profile)
        picture = _run([f"--screenshot={shot}", f"--window-size={width},{height}", url], profile)
        assert dom.returncode == 0, dom.stderr[-2000:]
        assert picture.returncode == 0 and shot.is_file(), picture.stderr[-2000:]
        with Image.open(shot) as image:
            pixels = np.asarray(image.convert("RGB"))
    console = [
        line
        for output in (dom.stderr, picture.stderr)
        for line in output.splitlines()
        if ":CONSOLE" in line
    ]
    return Page(dom.stdout, pixels, console)


def has_content(pixels: np.ndarray, min_ink: float = 0.03, min_colors: int = 16) -> bool:
    """A screenshot that shows something: enough non-white pixels, more than a few colours."""
    ink = float((pixels.astype(np.int16).sum(axis=2) < 720).mean())
    colors = len(np.unique(pixels.reshape(-1, 3)[::7], axis=0))
    return ink >= min_ink and colors >= min_colors
