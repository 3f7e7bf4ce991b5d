"""globalopt: certified globally optimal multiview geometry (Kahl et al., IJCV 2008).

cv2-style: numpy in, numpy out, options in :class:`Params`, results described by a
:class:`Report`. Bad input raises :class:`error` (a ``ValueError``) naming the argument.
The project's own conic (SOCP) solver is exposed, for tests and experiments, as
:mod:`globalopt.conic`.
"""

from . import _globalopt
from ._globalopt import (
    NORM_L1_L1,
    NORM_L2_L1,
    NORM_L2_L2,
    STATUS_INFEASIBLE,
    STATUS_INVALID_INPUT,
    STATUS_ITERATION_LIMIT,
    STATUS_NUMERICAL_ERROR,
    STATUS_OPTIMAL,
    STATUS_TIME_LIMIT,
    LOCAL_AUTO,
    LOCAL_IPOPT,
    LOCAL_NATIVE,
    Params,
    Report,
    __version__,
    error,
)

from ._globalopt import estimateProjectionGlobal
from ._projection import findHomographyGlobal, solvePnPGlobal
from ._triangulation import triangulatePoints

if hasattr(_globalopt, "conic"):  # absent only in a build without the solver sources
    from . import conic

__all__ = [
    "NORM_L2_L2", "NORM_L2_L1", "NORM_L1_L1",
    "STATUS_OPTIMAL", "STATUS_ITERATION_LIMIT", "STATUS_TIME_LIMIT", "STATUS_INFEASIBLE",
    "STATUS_NUMERICAL_ERROR", "STATUS_INVALID_INPUT",
    "LOCAL_AUTO", "LOCAL_IPOPT", "LOCAL_NATIVE",
    "Params", "Report", "error", "__version__", "triangulatePoints",
    "estimateProjectionGlobal", "findHomographyGlobal", "solvePnPGlobal",
]
