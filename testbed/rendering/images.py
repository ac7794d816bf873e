"""Snapshot images as files: the label written on each, PNG writing, and the contact sheet."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from testbed.atomic import atomic_path
from testbed.errors import InputError

_HOLDS_RGB = (90, 230, 90)
_FAILS_RGB = (255, 70, 70)
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_FONT_CAP_PX = 21  # the height of a capital at font scale 1 [px], measured
LABEL_CAP_PX = 8.0  # a label's capitals where the image is shown [px]: small print, still legible
GAP = "   "  # between the parts of a line; a line too wide for the image breaks there first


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


def label(rgb: np.ndarray, title: str, q_table, force_N, moment_Nm, unit: str = "deg",
          shown_width_px: float | None = None) -> None:
    """Write the pose number, joint values (the controller's, as the plan's columns give them, in
    the tables' ``unit``: [deg], [mm] for slides) and
    load [N, N*m] on the image, in place, legible where it is shown ``shown_width_px`` wide
    (default: its own width)."""
    q_text = ", ".join(f"{v:.0f}" for v in q_table)
    lines = [f"{title}{GAP}q = ({q_text}) {unit}"]
    if np.any(force_N):
        lines.append("F = (" + ", ".join(f"{v:.0f}" for v in force_N) + ") N")
    if np.any(moment_Nm):
        lines.append("M = (" + ", ".join(f"{v:.0f}" for v in moment_Nm) + ") N*m")
    if len(lines) == 1:
        lines.append("no load")
    header(rgb, lines, shown_width_px)


def header(rgb: np.ndarray, lines: list[str], shown_width_px: float | None = None) -> None:
    """Write ``lines`` in white on a darkened band at the top of the image, in place, legible
    where the image is shown ``shown_width_px`` wide; a line too wide for the image is broken."""
    size, thickness, line_px = font(rgb.shape[1], shown_width_px)
    room = rgb.shape[1] - line_px
    lines = [row for line in lines for row in _rows(line.split(GAP), size, thickness, room)]
    band = rgb[: line_px * len(lines) + line_px // 2]
    band[:] = (0.45 * band).astype(np.uint8)  # darken behind the text so it reads on any scene
    for i, text in enumerate(lines):
        cv2.putText(rgb, text, (line_px // 2, line_px * (i + 1)), _FONT, size, (255, 255, 255),
                    thickness, cv2.LINE_AA)


def verdict_band(rgb: np.ndarray, parts: list[tuple[str, bool]],
                 shown_width_px: float | None = None) -> None:
    """Write ``parts`` (text, whether it holds) at the bottom of the image, in place, on as few
    lines as fit: green where it holds, red where it does not; legible where the image is shown
    ``shown_width_px`` wide."""
    size, thickness, line_px = font(rgb.shape[1], shown_width_px)
    rows: list[list[tuple[str, bool]]] = [[]]
    for part in parts:
        if rows[-1] and _width(GAP.join(t for t, _ in [*rows[-1], part]), size, thickness) > (
                rgb.shape[1] - line_px):
            rows.append([])
        rows[-1].append(part)
    band = rgb[-(line_px * len(rows) + line_px // 2):]
    band[:] = (0.3 * band).astype(np.uint8)
    for r, row in enumerate(rows):
        x, y = line_px // 2, rgb.shape[0] - line_px // 2 - line_px * (len(rows) - 1 - r)
        for text, holds in row:
            cv2.putText(rgb, text, (x, y), _FONT, size, _HOLDS_RGB if holds else _FAILS_RGB,
                        thickness, cv2.LINE_AA)
            x += _width(text + GAP, size, thickness)


def font(width_px: int, shown_width_px: float | None = None) -> tuple[float, int, int]:
    """The labels' font scale, stroke [px] and line height [px] on an image ``width_px`` wide
    shown ``shown_width_px`` wide (default, and at most: its own width, as a page shows an image),
    so that capitals are :data:`LABEL_CAP_PX` high where it is seen (a contact sheet shrinks its
    tiles)."""
    cap_px = LABEL_CAP_PX * width_px / min(shown_width_px or width_px, width_px)
    return cap_px / _FONT_CAP_PX, max(1, round(cap_px / 7)), max(12, round(1.8 * cap_px))


def _width(text: str, size: float, thickness: int) -> int:
    return cv2.getTextSize(text, _FONT, size, thickness)[0][0]


def _rows(parts: list[str], size: float, thickness: int, room_px: int) -> list[str]:
    """``parts`` joined into lines no wider than ``room_px`` where they can be; a part too wide
    alone is broken between its words."""
    rows: list[str] = []
    for part in parts:
        if rows and _width(rows[-1] + GAP + part, size, thickness) <= room_px:
            rows[-1] += GAP + part
            continue
        line = ""
        for word in part.split(" "):
            if line and _width(f"{line} {word}", size, thickness) > room_px:
                rows.append(line)
                line = word
            else:
                line = f"{line} {word}" if line else word
        rows.append(line)
    return rows


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Write an RGB image as PNG atomically."""
    _write_bgr(path, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))


def _write_bgr(path: Path, bgr: np.ndarray) -> None:
    ok, encoded = cv2.imencode(".png", bgr)
    if not ok:
        raise RuntimeError(f"OpenCV could not encode {path}")
    with atomic_path(path) as tmp:
        tmp.write_bytes(encoded.tobytes())
