"""globalopt.triangulatePoints: the two cv2 forms in one function (dispatch on the first argument)."""

from . import _globalopt


def triangulatePoints(*args, params=None, progress=None, **kwargs):
    """Certified globally optimal triangulation.

    Two forms, as in OpenCV:

    * ``points4D = triangulatePoints(projMatr1, projMatr2, projPoints1, projPoints2)`` — exactly
      ``cv2.triangulatePoints``: 3x4 cameras, 2xN / Nx2 / Nx1x2 points (float32 or float64), a 4xN
      homogeneous result (float64 if an input is, else float32), certified NORM_L2_L2 at relTol 1 %.
      A point that cannot be triangulated is (0, 0, 0, 0).
    * ``points3d, report = triangulatePoints(points2d, projectionMatrices, params=None, progress=None)``
      — N views, M points: ``points2d`` one 2xM (or Mx2) array per view, NaN where unseen;
      ``points3d`` 3xM float64 (NaN where there is no result); ``report`` a :class:`Report` whose
      ``item*`` arrays hold one entry per point. ``progress(done, total)`` is called from the calling
      thread about every 0.1 s; return False to cancel.

    Bad arrays raise :class:`globalopt.error` naming the argument.
    """
    names = ("projMatr1", "projMatr2", "projPoints1", "projPoints2")
    if len(args) + len([k for k in kwargs if k in names]) == 4 and params is None and progress is None:
        values = list(args) + [kwargs.pop(n) for n in names[len(args):] if n in kwargs]
        if kwargs:
            raise TypeError("triangulatePoints() got unexpected keyword arguments %s" % sorted(kwargs))
        return _globalopt._triangulate_two_view(*values)
    pts = kwargs.pop("points2d", None)
    Ps = kwargs.pop("projectionMatrices", None)
    rest = list(args)
    if pts is None and rest:
        pts = rest.pop(0)
    if Ps is None and rest:
        Ps = rest.pop(0)
    if params is None and rest:
        params = rest.pop(0)
    if rest or kwargs:
        raise TypeError("triangulatePoints(points2d, projectionMatrices, params=None, progress=None): "
                        "unexpected arguments")
    if pts is None or Ps is None:
        raise TypeError("triangulatePoints needs (projMatr1, projMatr2, projPoints1, projPoints2) or "
                        "(points2d, projectionMatrices[, params])")
    if params is None:
        params = _globalopt.Params()
    return _globalopt._triangulate_batch(pts, Ps, params, progress)
