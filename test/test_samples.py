"""samples/paper_experiments.py runs (a quick configuration), writes its figures, and what it prints
for the real data agrees with its own local baseline: every answer certified, the certified L2_L2 error
no larger than the DLT + Levenberg–Marquardt one it is compared with."""

import pathlib
import sys

import cv2
import numpy as np

SAMPLES = pathlib.Path(__file__).resolve().parents[1] / "samples"
sys.path.insert(0, str(SAMPLES))
import paper_experiments as pe  # noqa: E402


def test_paper_experiments_quick(tmp_path, capsys):
    pe.uncertified.clear()
    results = pe.run_real(tmp_path, max_tracks=60)
    assert not pe.uncertified, pe.uncertified
    assert set(results) == {"dinosaur triangulation", "dinosaur resection", "corridor triangulation",
                            "corridor resection"}
    for exp, res in results.items():
        bundle, l2 = np.asarray(res["Bundle"][0]), np.asarray(res["L2_L2"][0])
        assert bundle.size > 0 and bundle.size == l2.size, exp
        # Each L2_L2 answer is certified within 1 % of the optimal cost Σ‖r‖², so its RMS is within
        # √1.01 of any camera's or point's that sees the points in front; the local one does here.
        assert np.all(l2 <= bundle * np.sqrt(1.01) + 1e-9), (exp, np.max(l2 - bundle))
    out = capsys.readouterr().out
    for table in ("Table 3", "Table 4", "Table 5"):
        assert table in out
    assert pe.main(["--only", "synthetic", "--trials", "2", "--out", str(tmp_path)]) == 0
    for name in ("tables_3_5_real_times", "fig4_forward_motion", "fig5_outlier", "fig6_resection",
                 "fig7_tolerance_triangulation", "fig7_tolerance_resection"):
        img = cv2.imread(str(tmp_path / (name + ".png")))
        assert img is not None and img.shape[0] >= 300 and img.shape[1] >= 500, name
        assert img.std() > 10, name  # something was drawn
