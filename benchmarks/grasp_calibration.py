"""Calibration that holds on classes the model never saw: a temperature fitted leave-classes-out.

    python benchmarks/grasp_validation.py data/benchmark --candidate one '{"arch": {"members": 1}}' --seeds 0 \
        --save-probs /tmp/loco
    python benchmarks/grasp_calibration.py /tmp/loco_one.npz [--model MODEL_DIR --dataset data/benchmark]

The first command trains one model per fold of the seen classes with the fold held out and saves the held-out
(*pseudo-unseen*) windows' probabilities. This script fits one temperature T for the three heads,
``p' = sigmoid(logit(p) / T)``, by the binary cross-entropy against Table I's sets:

- **cross-fitted**: for each fold, T is fitted on the other folds and applied to this one; the pooled expected
  calibration error (ECE, :func:`dvsgrasp.grasp.expected_calibration_error`) says how well a temperature chosen
  without a class carries over to it;
- **on all folds**: the T a model would ship with.

With ``--model`` and ``--dataset`` it also applies that T once to the model's Table III columns (the held-out seen
instance, and the five unseen classes: the only place they are touched) and reports the ECE before and after. A temperature keeps
every decision (the order of a head's probabilities is unchanged); it changes what a confidence threshold means.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from scipy.optimize import minimize_scalar

from dvsgrasp.grasp import expected_calibration_error, grasp_targets

EPS = 1e-7


def _logit(p: np.ndarray) -> np.ndarray:
    p = np.clip(np.asarray(p, dtype=np.float64), EPS, 1 - EPS)
    return np.log(p / (1 - p))


def scaled(p: np.ndarray, t: float) -> np.ndarray:
    """The probabilities with temperature ``t``."""
    return 1.0 / (1.0 + np.exp(-_logit(p) / t))


def fit_temperature(p: np.ndarray, targets: np.ndarray) -> float:
    """The T minimising the heads' mean binary cross-entropy (searched over log T in [-3, 3])."""
    z = _logit(p)
    y = targets.astype(np.float64)

    def loss(log_t: float) -> float:
        s = z / np.exp(log_t)
        return float(np.mean(np.logaddexp(0, s) - y * s))  # BCE of sigmoid(s), stable

    return float(np.exp(minimize_scalar(loss, bounds=(-3, 3), method="bounded").x))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("probs", help="the .npz of grasp_validation.py --save-probs")
    ap.add_argument("--model", help="a model directory to apply the temperature to (its unseen column)")
    ap.add_argument("--dataset", help="the benchmark of --model")
    args = ap.parse_args()
    z = np.load(args.probs)
    p, classes, fold = z["probs"], z["classes"].astype(str), z["fold"]
    targets = grasp_targets(classes)
    out: dict[str, float] = {"windows": int(len(p)), "ece_raw": expected_calibration_error(p, classes)}
    cross = np.empty_like(p, dtype=np.float64)
    ts = []
    for f in np.unique(fold):
        t = fit_temperature(p[fold != f], targets[fold != f])
        ts.append(t)
        cross[fold == f] = scaled(p[fold == f], t)
    out["ece_cross_fitted"] = expected_calibration_error(cross, classes)
    out["temperature_per_fold"] = [round(t, 3) for t in ts]
    out["temperature"] = fit_temperature(p, targets)
    print(f"pseudo-unseen windows: {out['windows']}; ECE raw {out['ece_raw']:.3f}, with a temperature fitted on the "
          f"other folds {out['ece_cross_fitted']:.3f} (T per fold {out['temperature_per_fold']}); T on all folds "
          f"{out['temperature']:.3f}")
    if args.model and args.dataset:
        from dvsgrasp.evaluate._grasp import _split_of
        from dvsgrasp.grasp import load_grasp_data, load_model

        cnn = load_model(args.model)
        inp = cnn.metadata.get("input", {})
        data = load_grasp_data(args.dataset, orientation=inp.get("orientation", "prst"), size=cnn.input_size,
                               scale=inp.get("scale", "sensor"), noise_filter=inp.get("noise_filter", True),
                               progress=False)
        split = _split_of(data, cnn.metadata)
        for col, key in (("seen", "test_seen"), ("unseen", "test_unseen")):
            d = data.subset(split[key])
            q = cnn.predict(d.inputs)
            out[f"{col}_ece_raw"] = expected_calibration_error(q, d.classes)
            out[f"{col}_ece_scaled"] = expected_calibration_error(scaled(q, out["temperature"]), d.classes)
            print(f"{args.model}: {col} column ({len(d)} windows) ECE {out[f'{col}_ece_raw']:.3f} -> "
                  f"{out[f'{col}_ece_scaled']:.3f} with T = {out['temperature']:.3f}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
