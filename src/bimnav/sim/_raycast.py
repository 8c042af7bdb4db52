"""Compiled ray marching on the world grid (numba), with the lidar's glass model."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

FREE, WALL, GLASS = 0, 1, 2


THROUGH, RETURNED, SPURIOUS, MIRRORED = 0, 1, 2, 3  # what a beam does at a pane


@njit(cache=True)
def _at_glass(angle, normal, draws, mirrored, p_normal_return, p_oblique_pass, normal_incidence_rad, p_mirror):
    """What a beam heading ``angle`` does at a pane whose normal is ``normal`` (see :func:`cast`)."""
    # angle between the beam and the pane's normal line: 0 head on, pi/2 grazing
    incidence = abs((angle - normal + math.pi / 2) % math.pi - math.pi / 2)
    if incidence <= normal_incidence_rad:
        return RETURNED if draws[0] < p_normal_return else THROUGH
    if draws[1] >= p_oblique_pass:
        return MIRRORED if not mirrored and draws[3] < p_mirror else SPURIOUS
    return THROUGH


@njit(cache=True)
def _nearest(segments, start, listed, cell, ox, oy, dx, dy, lo, hi, skip):
    """The nearest of the segments listed for ``cell`` that the ray ``(ox, oy) + s (dx, dy)`` meets at
    ``lo <= s <= hi`` (``skip`` left out): ``(s, index)``, or ``(inf, -1)``."""
    best, which = np.inf, -1
    for k in range(start[cell], start[cell + 1]):
        e = listed[k]
        if e == skip:
            continue
        ex, ey = segments[e, 2] - segments[e, 0], segments[e, 3] - segments[e, 1]
        den = dx * ey - dy * ex
        if abs(den) < 1e-12:
            continue  # along the segment: it meets the segments at its ends instead
        wx, wy = segments[e, 0] - ox, segments[e, 1] - oy
        u = (wx * dy - wy * dx) / den
        if u < -1e-9 or u > 1.0 + 1e-9:
            continue
        s = (wx * ey - wy * ex) / den
        if lo <= s <= hi and s < best:
            best, which = s, e
    return best, which


@njit(cache=True)
def cast(cells, static, exact, normals, segments, glass, seg_normal, start, listed, x0, y0, res, angles, max_range,
         draws, p_normal_return, p_oblique_pass, normal_incidence_rad, spurious_spread, p_mirror):
    """Ranges along ``angles`` from world point ``(x0, y0)`` (grid frame: origin at 0, 0).

    The beam walks the grid (Amanatides & Woo). In a cell that is ``exact`` and as the world has it
    (``cells == static``), it meets the ``segments`` listed for the cell (``start`` / ``listed``, cell units:
    :class:`bimnav.sim.surfaces.Surfaces`), each a wall's face or, where ``glass``, a pane's with the normal
    ``seg_normal``: it stops at the first wall face, and a pane's second face is where it leaves that pane.
    Any other cell not FREE (a walker, a box, a closed door) it meets where it enters it: a WALL stops it,
    a GLASS cell is a pane with the normal ``normals`` of the cell, the rest of it the same glass.

    At glass it returns with probability ``p_normal_return`` when it meets the pane within
    ``normal_incidence_rad`` of its normal (specular reflection back to the sensor). At oblique incidence
    it passes through with probability ``p_oblique_pass``; otherwise, with probability ``p_mirror``, the
    pane mirrors it (it goes on along the reflected direction, and the lidar reports the whole path's
    length along the beam it sent: a phantom point behind the glass, where the mirror image of what it hit
    would be), and else it returns spuriously, up to ``spurious_spread`` times the pane's distance
    (multipath). A beam is mirrored once at most. ``draws`` holds four uniform numbers per beam. Beams
    that hit nothing return ``inf``.
    """
    rows, cols = cells.shape
    out = np.full(angles.shape[0], np.inf)
    limit = max_range / res
    for i in range(angles.shape[0]):
        gx, gy = x0 / res, y0 / res
        angle = angles[i]
        travelled = 0.0  # cell units, on the legs before this one
        mirrored = False
        passed_glass = False  # in a glass cell's pane
        in_pane = False  # between a pane's faces
        skip = -1  # the pane a mirrored leg starts on
        done = False
        while not done:
            dx, dy = math.cos(angle), math.sin(angle)
            cx, cy = int(math.floor(gx)), int(math.floor(gy))
            step_x = 1 if dx > 0 else -1
            step_y = 1 if dy > 0 else -1
            t_dx = abs(1.0 / dx) if dx != 0 else np.inf
            t_dy = abs(1.0 / dy) if dy != 0 else np.inf
            t_x = ((cx + 1 - gx) if dx > 0 else (gx - cx)) * t_dx if dx != 0 else np.inf
            t_y = ((cy + 1 - gy) if dy > 0 else (gy - cy)) * t_dy if dy != 0 else np.inf
            t = 0.0
            after = -1.0  # on this leg, the faces before this were dealt with
            done = True
            stopped = False
            while travelled + t <= limit and not stopped:
                if cx < 0 or cy < 0 or cx >= cols or cy >= rows:
                    break
                kind = cells[cy, cx]
                if kind != static[cy, cx] or (kind != FREE and not exact[cy, cx]):
                    if kind == WALL:
                        out[i] = (travelled + t) * res
                        break
                    if kind == GLASS and not passed_glass:
                        what = _at_glass(angle, normals[cy, cx], draws[i], mirrored, p_normal_return,
                                         p_oblique_pass, normal_incidence_rad, p_mirror)
                        if what == RETURNED:
                            out[i] = (travelled + t) * res
                            break
                        if what == SPURIOUS:
                            out[i] = (travelled + t) * res * (1.0 + spurious_spread * draws[i, 2])
                            break
                        if what == MIRRORED:
                            gx, gy = gx + dx * t, gy + dy * t
                            travelled += t
                            angle = 2.0 * normals[cy, cx] - math.pi - angle
                            mirrored = True
                            done = False
                            break
                        passed_glass = True  # through the pane: the rest of it is the same glass
                    elif kind != GLASS:
                        passed_glass = False
                else:
                    passed_glass = False
                    hi = min(t_x, t_y)
                    while True:
                        s, e = _nearest(segments, start, listed, cy * cols + cx, gx, gy, dx, dy, max(t, after) - 1e-9,
                                        hi + 1e-9, skip)
                        if e < 0 or travelled + s > limit:
                            break
                        after, skip = s, e
                        if not glass[e]:
                            out[i] = (travelled + s) * res
                            stopped = True
                            break
                        if in_pane:  # its far face: out of the pane
                            in_pane = False
                            continue
                        what = _at_glass(angle, seg_normal[e], draws[i], mirrored, p_normal_return, p_oblique_pass,
                                         normal_incidence_rad, p_mirror)
                        if what == THROUGH:
                            in_pane = True
                            continue
                        stopped = True
                        if what == RETURNED:
                            out[i] = (travelled + s) * res
                        elif what == SPURIOUS:
                            out[i] = (travelled + s) * res * (1.0 + spurious_spread * draws[i, 2])
                        else:  # on along the reflected direction, from where it met the pane
                            gx, gy = gx + dx * s, gy + dy * s
                            travelled += s
                            angle = 2.0 * seg_normal[e] - math.pi - angle
                            mirrored = True
                            done = False
                        break
                    if stopped:
                        break
                if t_x < t_y:
                    t = t_x
                    t_x += t_dx
                    cx += step_x
                else:
                    t = t_y
                    t_y += t_dy
                    cy += step_y
            # a mirrored leg starts inside a glass cell: it must leave the glass before meeting it again
            passed_glass = not done
    return out


@njit(cache=True)
def line_blocked(heights, x0, y0, z0, x1, y1, z1, res):
    """Whether the 3-D segment between two points passes through something: a cell whose obstacle
    height (0 free, inf a wall, a box's height) is above the segment where it crosses the cell."""
    length = math.hypot(x1 - x0, y1 - y0)
    n = int(length / (res * 0.5)) + 1
    rows, cols = heights.shape
    for k in range(1, n):
        f = k / n
        cx = int(math.floor((x0 + (x1 - x0) * f) / res))
        cy = int(math.floor((y0 + (y1 - y0) * f) / res))
        if 0 <= cx < cols and 0 <= cy < rows and heights[cy, cx] > z0 + (z1 - z0) * f:
            return True
    return False


@njit(cache=True)
def lines_blocked(heights, x0, y0, z0, ends, res):
    """:func:`line_blocked` from one point to each of the points ``ends`` (N×3, grid frame)."""
    out = np.zeros(ends.shape[0], np.bool_)
    for i in range(ends.shape[0]):
        out[i] = line_blocked(heights, x0, y0, z0, ends[i, 0], ends[i, 1], ends[i, 2], res)
    return out


@njit(cache=True)
def footprint_hits(occupied, xs, ys, res):
    """Whether any of the footprint sample points (grid frame) lies on an occupied cell."""
    rows, cols = occupied.shape
    for k in range(xs.shape[0]):
        cx = int(math.floor(xs[k] / res))
        cy = int(math.floor(ys[k] / res))
        if cx < 0 or cy < 0 or cx >= cols or cy >= rows or occupied[cy, cx]:
            return True
    return False


@njit(cache=True)
def footprint_collides(cells, fx, fy, x, y, c, s, lx, ly, res):
    """Whether the footprint sample points ``(fx, fy)`` (robot frame), placed at world ``(x, y)`` with
    heading cosine ``c`` and sine ``s`` and shifted by ``(lx, ly)`` into the grid frame, meet a cell of
    ``cells`` that is not FREE (or leave the grid): :func:`footprint_hits` of those points on
    ``cells != FREE``, the same arithmetic, with no array made per call."""
    rows, cols = cells.shape
    for k in range(fx.shape[0]):
        px = x + fx[k] * c - fy[k] * s
        py = y + fx[k] * s + fy[k] * c
        cx = int(math.floor((px + lx) / res))
        cy = int(math.floor((py + ly) / res))
        if cx < 0 or cy < 0 or cx >= cols or cy >= rows or cells[cy, cx] != FREE:
            return True
    return False


@njit(cache=True)
def move_discs(cells, static, old_rows, old_cols, new_rows, new_cols, disc_rows, disc_cols, disc_of):
    """Move the walkers' discs on ``cells``: every disc cell of the old centres back to ``static``,
    then every disc cell of the new centres a WALL (cells off the grid skipped). Walker ``k`` is
    centred on ``(rows[k], cols[k])``; its disc's cell offsets are ``disc_rows/cols[disc_of[k]:
    disc_of[k + 1]]``."""
    rows, cols = cells.shape
    for k in range(old_rows.shape[0]):
        for j in range(disc_of[k], disc_of[k + 1]):
            r, c = old_rows[k] + disc_rows[j], old_cols[k] + disc_cols[j]
            if 0 <= r < rows and 0 <= c < cols:
                cells[r, c] = static[r, c]
    for k in range(new_rows.shape[0]):
        for j in range(disc_of[k], disc_of[k + 1]):
            r, c = new_rows[k] + disc_rows[j], new_cols[k] + disc_cols[j]
            if 0 <= r < rows and 0 <= c < cols:
                cells[r, c] = WALL
