"""Snapshot images as files: the label written on each, PNG writing, and the contact sheet."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from testbed.atomic import atomic_path
from testbed.errors import InputError

HOLDS_RGB = (90, 230, 90)
FAILS_RGB = (255, 70, 70)


def contact_sheet(paths: list[Path], out_path: str | Path, columns: int = 4) -> Path | None:
    """Tile images (all of one size) into a grid, row by row, black where the last row is short.

    Returns:
        ``out_path``, or None if there are no images (rendering was unavailable).
    """
    if columns < 1:
        raise InputError(f"a contact sheet needs at least 1 column, got {columns}")
    if not paths:
        return None
    images = [cv2.imread(str(p), cv2.IMREAD_COLOR) for p in paths]
    missing = [str(p) for p, image in zip(paths, images, strict=True) if image is None]
    if missing:
        raise InputError(f"cannot read image(s) {', '.join(missing)}; render them again")
    shapes = {image.shape for image in images}
    if len(shapes) != 1:
        raise InputError(f"contact sheet images differ in size ({sorted(shapes)}); render them "
                         f"with one --width and --height")
    columns = min(columns, len(images))
    rows = -(-len(images) // columns)
    blank = np.zeros_like(images[0])
    images += [blank] * (rows * columns - len(images))
    sheet = np.vstack([np.hstack(images[r * columns:(r + 1) * columns]) for r in range(rows)])
    out_path = Path(out_path)
    _write_bgr(out_path, sheet)
    return out_path


def label(rgb: np.ndarray, title: str, q_table, force_N, moment_Nm, unit: str = "deg") -> None:
    """Write the pose number, joint values (in the tables' ``unit``: [deg], [mm] for slides) and
    load [N, N*m] on the image, in place."""
    q_text = ", ".join(f"{v:.0f}" for v in q_table)
    lines = [f"{title}   q = ({q_text}) {unit}"]
    if np.any(force_N):
        lines.append("F = (" + ", ".join(f"{v:.0f}" for v in force_N) + ") N")
    if np.any(moment_Nm):
        lines.append("M = (" + ", ".join(f"{v:.0f}" for v in moment_Nm) + ") N*m")
    if len(lines) == 1:
        lines.append("no load")
    header(rgb, lines)


def header(rgb: np.ndarray, lines: list[str]) -> None:
    """Write ``lines`` in white on a darkened band at the top of the image, in place."""
    size, thickness, line_px = _font(rgb)
    band = rgb[: line_px * len(lines) + line_px // 2]
    band[:] = (0.45 * band).astype(np.uint8)  # darken behind the text so it reads on any scene
    for i, text in enumerate(lines):
        cv2.putText(rgb, text, (line_px // 2, line_px * (i + 1)), cv2.FONT_HERSHEY_SIMPLEX,
                    size, (255, 255, 255), thickness, cv2.LINE_AA)


def verdict_band(rgb: np.ndarray, parts: list[tuple[str, bool]]) -> None:
    """Write ``parts`` (text, whether it holds) on one line at the bottom of the image, in place:
    green where it holds, red where it does not."""
    size, thickness, line_px = _font(rgb)
    band = rgb[-(line_px + line_px // 2):]
    band[:] = (0.3 * band).astype(np.uint8)
    x = line_px // 2
    for text, holds in parts:
        cv2.putText(rgb, text, (x, rgb.shape[0] - line_px // 2), cv2.FONT_HERSHEY_SIMPLEX, size,
                    HOLDS_RGB if holds else FAILS_RGB, thickness, cv2.LINE_AA)
        x += cv2.getTextSize(text + "   ", cv2.FONT_HERSHEY_SIMPLEX, size, thickness)[0][0]


def _font(rgb: np.ndarray) -> tuple[float, int, int]:
    """The labels' font scale, stroke [px] and line height [px], sized to the image's width."""
    scale = rgb.shape[1] / 1000.0
    return 0.9 * scale, max(1, int(2 * scale)), max(12, int(30 * scale))


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Write an RGB image as PNG atomically."""
    _write_bgr(path, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))


def _write_bgr(path: Path, bgr: np.ndarray) -> None:
    ok, encoded = cv2.imencode(".png", bgr)
    if not ok:
        raise RuntimeError(f"OpenCV could not encode {path}")
    with atomic_path(path) as tmp:
        tmp.write_bytes(encoded.tobytes())
