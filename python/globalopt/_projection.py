"""globalopt.findHomographyGlobal: cv2.findHomography's signature and outputs."""

from . import _globalopt


def findHomographyGlobal(srcPoints, dstPoints, method=0, ransacReprojThreshold=3.0, mask=None, maxIters=2000,
                         confidence=0.995, params=None, *, return_report=False):
    """``H, mask = findHomographyGlobal(srcPoints, dstPoints, method=0, ransacReprojThreshold=3, ...)``.

    As ``cv2.findHomography``: method 0 uses every point; cv2.RANSAC, cv2.LMEDS, cv2.RHO and the USAC
    methods select inliers with cv2.findHomography itself first, then the certified optimum over them
    is returned. H is 3x3 float64 with H[2, 2] = 1 (None where OpenCV would give an empty result);
    mask is Nx1 uint8. ``return_report=True`` returns ``(H, mask, report)``. ``mask`` (an output in
    cv2) is accepted and ignored.
    """
    H, m, report = _globalopt._find_homography_global(srcPoints, dstPoints, method, ransacReprojThreshold,
                                                      maxIters, confidence, params)
    return (H, m, report) if return_report else (H, m)


def solvePnPGlobal(objectPoints, imagePoints, cameraMatrix, distCoeffs=None, rvec=None, tvec=None,
                   useExtrinsicGuess=False, params=None, *, return_report=False):
    """``ok, rvec, tvec = solvePnPGlobal(objectPoints, imagePoints, cameraMatrix, distCoeffs)``.

    As ``cv2.solvePnP`` (rvec/tvec 3x1 float64, Rodrigues), with the pose that minimises the sum of
    squared pixel errors certified globally optimal (``params.norm`` must be NORM_L2_L2). Distortion is
    removed from the image points first; residuals are pixels of the undistorted image. ``rvec``,
    ``tvec`` and ``useExtrinsicGuess`` are accepted for cv2 compatibility and ignored (the search is
    global). ``return_report=True`` returns ``(ok, rvec, tvec, report)``.
    """
    ok, r, t, report = _globalopt._solve_pnp_global(objectPoints, imagePoints, cameraMatrix, distCoeffs, params)
    return (ok, r, t, report) if return_report else (ok, r, t)
