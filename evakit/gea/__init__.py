"""Gait-emotion association (paper Sections 3.3-3.4) and perceived-emotion prediction (3.5).

- :mod:`evakit.gea.ratings`: read and validate perception ratings (``gait_id, rater, emotion,
  rating``), per-gait means (eq. 1).
- :mod:`evakit.gea.association`: labels with the threshold theta, ``gea.csv``, GEA(e) sets,
  the emotion distribution (Fig. 4) and the response correlation (Table 1).
- :mod:`evakit.gea.classifier`: the PEP classifier (RBF SVM), cross-validation, prediction.
- :mod:`evakit.gea.figures`: the PNG figures.
"""
