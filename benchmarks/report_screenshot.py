"""Render a run folder's HTML report in headless Chromium and save a PNG screenshot: the
visual check of ``landing-opt report`` (not part of the test suite, which parses the
HTML instead).

Usage::

    python benchmarks/report_screenshot.py RUN_OR_REPORT.html OUT.png [--height PX]

A run folder is reported first (``RUN/report.html``).  Needs ``/usr/bin/chromium``
(Debian: ``apt-get install chromium``) or ``--chromium PATH``; the page is self-contained,
so Chromium loads nothing from the network.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from moo.evaluations.run_store import StoreError
from moo.studies.report import write_report

DEFAULT_CHROMIUM = "/usr/bin/chromium"


def screenshot(
    page: Path, png: Path, chromium: str = DEFAULT_CHROMIUM, width: int = 1200, height: int = 4000
) -> Path:
    """Render ``page`` (an HTML file) at ``width`` x ``height`` pixels into ``png``."""
    exe = shutil.which(chromium) or chromium
    if not Path(exe).exists():
        raise FileNotFoundError(f"{chromium}: no Chromium there (apt-get install chromium)")
    png.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as profile:
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            f"--window-size={width},{height}",
            f"--screenshot={png.resolve()}",
            page.resolve().as_uri(),
        ]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    if done.returncode != 0 or not png.exists() or png.stat().st_size == 0:
        raise RuntimeError(f"chromium failed ({done.returncode}): {done.stderr.strip()[-400:]}")
    return png


def main(argv: list[str] | None = None) -> int:
    """Command line: report (when given a run folder), then screenshot."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("source", type=Path, help="a run folder or a report's HTML file")
    ap.add_argument("png", type=Path, help="screenshot to write")
    ap.add_argument("--chromium", default=DEFAULT_CHROMIUM, help="Chromium executable")
    ap.add_argument("--width", type=int, default=1200, help="window width, px (1200)")
    ap.add_argument("--height", type=int, default=4000, help="window height, px (4000)")
    args = ap.parse_args(argv)
    try:
        page = write_report(args.source) if args.source.is_dir() else args.source
        png = screenshot(page, args.png, args.chromium, args.width, args.height)
    except (StoreError, FileNotFoundError, RuntimeError, subprocess.TimeoutExpired) as exc:
        print(f"report_screenshot: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {png} ({png.stat().st_size} bytes) from {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
