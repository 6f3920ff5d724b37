"""Pseudosection: classify every pixel from its local-spectrum peaks (sections 3.2, 3.4).

Features per pixel (from the dominant and secondary peaks): dominant wavenumber ``|k1|``, its
dip (``ky`` alone is ambiguous in sign on the ``kx = 0`` line), ``log`` dominant amplitude,
secondary/dominant amplitude ratio, secondary wavenumber and the dominant peak's energy
fraction.  They are standardised and clustered with seeded k-means (scikit-learn), all pixels
at once.  :class:`PseudosectionClassifier` is a scikit-learn estimator, so the classes learnt on
one section can label another (``predict``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, ClusterMixin
from sklearn.cluster import KMeans

from ipsw9.seismic.peaks import PeakSet

__all__ = ["FEATURE_NAMES", "PseudosectionClassifier", "PseudosectionResult", "peak_features",
           "pseudosection"]

FEATURE_NAMES = ("wavenumber_1", "dip_deg_1", "log_amplitude_1", "amplitude_ratio_2_1",
                 "wavenumber_2", "energy_fraction_1")


def peak_features(peaks: PeakSet) -> np.ndarray:
    """(npix, 6) feature matrix in the order of ``FEATURE_NAMES`` (needs >= 2 peaks per pixel)."""
    a = peaks.amplitude
    if a.shape[1] < 2:
        raise ValueError("the pseudosection needs at least 2 peaks per pixel (n_peaks >= 2)")
    tiny = np.finfo(float).tiny
    a1 = np.maximum(a[:, 0], tiny)
    return np.column_stack([
        peaks.wavenumber[:, 0], peaks.dip_deg[:, 0], np.log(a1), a[:, 1] / a1,
        peaks.wavenumber[:, 1], peaks.energy_fraction[:, 0],
    ])


class PseudosectionClassifier(ClusterMixin, BaseEstimator):
    """k-means classes of pixels from their peak features, labels ordered by ``|k1|``.

    Parameters
    ----------
    n_classes : number of classes.
    seed : k-means seed.
    n_init : k-means restarts.

    Attributes (after ``fit``)
    --------------------------
    mean_, scale_ : (6,) standardisation of the features;
    centres_ : (n_classes, 6) class means in feature units, ordered by dominant wavenumber;
    labels_ : (npix,) labels of the training pixels; inertia_, n_iter_.
    """

    def __init__(self, n_classes: int = 6, seed: int = 0, n_init: int = 4) -> None:
        self.n_classes = n_classes
        self.seed = seed
        self.n_init = n_init

    @staticmethod
    def _features(x: PeakSet | np.ndarray) -> np.ndarray:
        return peak_features(x) if isinstance(x, PeakSet) else np.asarray(x, dtype=float)

    def fit(self, x: PeakSet | np.ndarray, y: None = None) -> PseudosectionClassifier:
        feats = self._features(x)
        self.mean_ = feats.mean(axis=0)
        sd = feats.std(axis=0)
        self.scale_ = np.where(sd > 0, sd, 1.0)
        z = (feats - self.mean_) / self.scale_
        self.kmeans_ = KMeans(n_clusters=self.n_classes, random_state=self.seed,
                              n_init=self.n_init).fit(z)
        # Relabel by mean dominant wavenumber so colours mean the same thing across runs/data.
        lab = self.kmeans_.labels_
        centres = np.array([feats[lab == c].mean(0) if np.any(lab == c)
                            else np.full(feats.shape[1], np.nan) for c in range(self.n_classes)])
        order = np.argsort(centres[:, 0])
        self.relabel_ = np.empty(self.n_classes, dtype=np.int16)
        self.relabel_[order] = np.arange(self.n_classes)
        self.centres_ = centres[order]
        self.labels_ = self.relabel_[lab]
        self.inertia_ = float(self.kmeans_.inertia_)
        self.n_iter_ = int(self.kmeans_.n_iter_)
        return self

    def predict(self, x: PeakSet | np.ndarray) -> np.ndarray:
        """Labels (npix,) of new pixels, standardised with the training section's scale."""
        z = (self._features(x) - self.mean_) / self.scale_
        return self.relabel_[self.kmeans_.predict(z)]


@dataclass
class PseudosectionResult:
    """``classes`` (Ny, Nx) int16 labels ordered by mean dominant wavenumber; ``centres``
    (n_classes, 6) in feature units; ``inertia`` of the standardised fit; ``n_iter``."""

    classes: np.ndarray
    centres: np.ndarray
    inertia: float
    n_iter: int

    @property
    def n_classes(self) -> int:
        return int(self.centres.shape[0])

    def stats(self) -> dict[str, object]:
        """The step's ``classes_stats.json``: counts and mean dominant |k| per class."""
        return {"n_classes": self.n_classes, "inertia": self.inertia,
                "class_counts": np.bincount(self.classes.ravel(),
                                            minlength=self.n_classes).tolist(),
                "class_mean_wavenumber_cps": self.centres[:, 0].tolist()}

    def summary_frame(self) -> pd.DataFrame:
        """One row per class: pixel count and centre in feature units (``FEATURE_NAMES``)."""
        df = pd.DataFrame(self.centres, columns=list(FEATURE_NAMES)[: self.centres.shape[1]])
        df.insert(0, "pixels", np.bincount(self.classes.ravel(), minlength=self.n_classes))
        df.insert(0, "class", np.arange(self.n_classes))
        return df


def pseudosection(peaks: PeakSet, shape: tuple[int, int], n_classes: int, *, seed: int,
                  n_init: int = 4) -> PseudosectionResult:
    """k-means classes of every pixel from its peak features (pixels in row-major order)."""
    if peaks.ky.shape[0] != shape[0] * shape[1]:
        raise ValueError(f"{peaks.ky.shape[0]} pixels of peaks for an image of shape {shape}")
    est = PseudosectionClassifier(n_classes, seed, n_init).fit(peaks)
    return PseudosectionResult(classes=est.labels_.reshape(shape).astype(np.int16),
                               centres=est.centres_, inertia=est.inertia_, n_iter=est.n_iter_)
