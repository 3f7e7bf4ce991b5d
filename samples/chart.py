"""Line charts drawn with OpenCV alone (cv2.line / cv2.putText), so the samples need no plotting
library: ``panel(...)`` draws one chart into an image, ``save(path, panels)`` puts panels side by side
and writes a PNG."""

import math

import cv2
import numpy as np

COLOURS = [(200, 90, 30), (40, 40, 220), (40, 160, 40), (150, 60, 170), (20, 150, 200), (90, 90, 90)]
FONT = cv2.FONT_HERSHEY_SIMPLEX


def _nice_ticks(lo, hi, count=5):
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        hi = lo + 1.0
    raw = (hi - lo) / count
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=10 * mag)
    first = math.floor(lo / step) * step
    ticks = []
    v = first
    while v <= hi + 1e-9 * step:
        ticks.append(round(v, 12))
        v += step
    return ticks


def _label(v):
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e4 or a < 1e-3:
        return "%.0e" % v
    return ("%.3f" % v).rstrip("0").rstrip(".")


def panel(title, xlabel, ylabel, series, size=(560, 400), logy=False, xlog=False):
    """series: list of (name, xs, ys); NaN values leave gaps. logy/xlog: log10 axes."""
    w, h = size
    img = np.full((h, w, 3), 255, np.uint8)
    left, right, top, bottom = 70, 15, 34, 52
    fx = (lambda x: math.log10(x)) if xlog else (lambda x: x)
    fy = (lambda y: math.log10(y)) if logy else (lambda y: y)
    pts = [(fx(x), fy(y)) for _, xs, ys in series for x, y in zip(xs, ys)
           if np.isfinite(x) and np.isfinite(y) and (not logy or y > 0) and (not xlog or x > 0)]
    if not pts:
        pts = [(0.0, 0.0), (1.0, 1.0)]
    xs_all, ys_all = zip(*pts)
    x0, x1 = min(xs_all), max(xs_all)
    y0, y1 = min(ys_all), max(ys_all)
    if not logy:
        y0 = min(y0, 0.0)
    if x1 <= x0:
        x1 = x0 + 1
    if y1 <= y0:
        y1 = y0 + 1
    y1 += 0.05 * (y1 - y0)
    decades = lambda a, b: list(range(math.floor(a), max(math.ceil(b), math.floor(a) + 1) + 1))  # noqa: E731
    xt = decades(x0, x1) if xlog else _nice_ticks(x0, x1)
    yt = decades(y0, y1) if logy else _nice_ticks(y0, y1)
    x0, x1 = min(x0, xt[0]), max(x1, xt[-1])
    y0, y1 = min(y0, yt[0]), max(y1, yt[-1])

    def px(x, y):
        return (int(round(left + (x - x0) / (x1 - x0) * (w - left - right))),
                int(round(h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom))))

    cv2.rectangle(img, (left, top), (w - right, h - bottom), (0, 0, 0), 1)
    for t in xt:
        p = px(t, y0)
        cv2.line(img, p, (p[0], p[1] - 4), (0, 0, 0), 1)
        s = _label(10 ** t if xlog else t)
        cv2.putText(img, s, (p[0] - 4 * len(s), p[1] + 16), FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    for t in yt:
        p = px(x0, t)
        cv2.line(img, p, (p[0] + 4, p[1]), (0, 0, 0), 1)
        cv2.line(img, (p[0] + 5, p[1]), (w - right, p[1]), (235, 235, 235), 1)
        s = _label(10 ** t if logy else t)
        cv2.putText(img, s, (max(2, p[0] - 8 * len(s) - 4), p[1] + 4), FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, title, (left, 22), FONT, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, xlabel, (left + (w - left - right) // 2 - 4 * len(xlabel), h - 14), FONT, 0.45,
                (0, 0, 0), 1, cv2.LINE_AA)
    ylab = np.full((18, h), 255, np.uint8)
    cv2.putText(ylab, ylabel, (max(2, h // 2 - 4 * len(ylabel)), 13), FONT, 0.45, 0, 1, cv2.LINE_AA)
    rot = cv2.rotate(ylab, cv2.ROTATE_90_COUNTERCLOCKWISE)
    img[:, 0:18][rot < 128] = 0
    for k, (name, xs, ys) in enumerate(series):
        c = COLOURS[k % len(COLOURS)]
        prev = None
        for x, y in zip(xs, ys):
            ok = np.isfinite(x) and np.isfinite(y) and (not logy or y > 0) and (not xlog or x > 0)
            if not ok:
                prev = None
                continue
            p = px(fx(x), fy(y))
            cv2.circle(img, p, 3, c, -1, cv2.LINE_AA)
            if prev is not None:
                cv2.line(img, prev, p, c, 2, cv2.LINE_AA)
            prev = p
        ly = top + 16 + 16 * k
        cv2.line(img, (w - right - 150, ly - 4), (w - right - 130, ly - 4), c, 2, cv2.LINE_AA)
        cv2.putText(img, name, (w - right - 125, ly), FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def save(path, panels):
    h = max(p.shape[0] for p in panels)
    padded = [np.vstack([p, np.full((h - p.shape[0], p.shape[1], 3), 255, np.uint8)]) for p in panels]
    if not cv2.imwrite(str(path), np.hstack(padded)):
        raise OSError("could not write %s" % path)
