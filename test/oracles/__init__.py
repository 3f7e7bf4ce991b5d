"""Independent oracles for the triangulation tests: code that shares nothing with globalopt.

Everything here is plain numpy / scipy / cv2, written from textbook formulas (Hartley & Zisserman,
"Multiple View Geometry", 2nd ed.) so that a bug in the library cannot hide behind the same bug in
its test:

- :mod:`oracles.geometry`: projection, the three costs, cheirality, DLT, F from two cameras;
- :mod:`oracles.two_view`: the exact two-view L2_L2 optimum (Hartley–Sturm's polynomial along the
  pencil of epipolar lines, plus a dense search of the same pencil) and a cv2.correctMatches helper;
- :mod:`oracles.local_search`: multi-start local search for any number of views and any norm,
  constrained to points in front of every camera;
- :mod:`oracles.scenes`: seeded synthetic cameras and points (realistic K, 640×480 images), the
  paper's §2 three-view example and its §6.1 setups;
- :mod:`oracles.data`: the real datasets (globalopt.datasets if present, else a private loader).
"""
