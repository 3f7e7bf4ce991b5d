from typing import Callable, Sequence, overload

import numpy
from numpy.typing import ArrayLike

from . import conic as conic

__version__: str

NORM_L2_L2: int
NORM_L2_L1: int
NORM_L1_L1: int

STATUS_OPTIMAL: int
STATUS_ITERATION_LIMIT: int
STATUS_TIME_LIMIT: int
STATUS_INFEASIBLE: int
STATUS_NUMERICAL_ERROR: int
STATUS_INVALID_INPUT: int

LOCAL_AUTO: int
LOCAL_IPOPT: int
LOCAL_NATIVE: int

class error(ValueError): ...

class Params:
    norm: int
    relTol: float
    absTol: float
    maxIterations: int
    timeLimit: float
    maxReprojError: float
    polish: bool
    localSolver: int
    numThreads: int
    def __init__(
        self,
        *,
        norm: int = ...,
        relTol: float = ...,
        absTol: float = ...,
        maxIterations: int = ...,
        timeLimit: float = ...,
        maxReprojError: float = ...,
        polish: bool = ...,
        localSolver: int = ...,
        numThreads: int = ...,
    ) -> None: ...
    def isValid(self) -> bool: ...
    def invalidReason(self) -> str: ...

class Report:
    status: int
    cost: float
    lowerBound: float
    gap: float
    iterations: int
    nodes: int
    socpSolves: int
    socpIterations: int
    timeTotal: float
    timeSocp: float
    timePolish: float
    timeInit: float
    message: str
    itemStatus: numpy.ndarray
    itemCost: numpy.ndarray
    itemLowerBound: numpy.ndarray
    itemGap: numpy.ndarray
    itemTime: numpy.ndarray
    itemIterations: numpy.ndarray
    itemNodes: numpy.ndarray
    itemSocpSolves: numpy.ndarray
    itemSocpIterations: numpy.ndarray
    itemMessage: list[str]
    def __init__(self, **fields: object) -> None: ...
    def brief(self) -> str: ...

@overload
def triangulatePoints(projMatr1: ArrayLike, projMatr2: ArrayLike, projPoints1: ArrayLike,
                      projPoints2: ArrayLike) -> numpy.ndarray: ...
@overload
def triangulatePoints(points2d: Sequence[ArrayLike], projectionMatrices: Sequence[ArrayLike],
                      params: Params | None = ..., *,
                      progress: Callable[[int, int], bool] | None = ...) -> tuple[numpy.ndarray, Report]: ...

def estimateProjectionGlobal(src: ArrayLike, dst: ArrayLike,
                             params: Params | None = ...) -> tuple[numpy.ndarray | None, Report]: ...
def findHomographyGlobal(srcPoints: ArrayLike, dstPoints: ArrayLike, method: int = ...,
                         ransacReprojThreshold: float = ..., mask: object = ..., maxIters: int = ...,
                         confidence: float = ..., params: Params | None = ..., *,
                         return_report: bool = ...) -> tuple: ...
def solvePnPGlobal(objectPoints: ArrayLike, imagePoints: ArrayLike, cameraMatrix: ArrayLike,
                   distCoeffs: ArrayLike | None = ..., rvec: object = ..., tvec: object = ...,
                   useExtrinsicGuess: bool = ..., params: Params | None = ..., *,
                   return_report: bool = ...) -> tuple: ...
