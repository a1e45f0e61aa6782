"""The three grasp CNNs (power, pinch, tripod) as one torch module — needed only to train and export.

torch is imported inside the functions here, never at module import, so ``import dvsgrasp.grasp``
and the run-time (:mod:`dvsgrasp.grasp._onnx`) work without it.

Architecture
------------
Each head is a small binary CNN on the 64 × 64 back-rotated frame::

    conv 5×5 /2 (c1) → ReLU → max-pool 2 → conv 3×3 (c2) → ReLU → max-pool 2
    → conv 3×3 (c3) → ReLU → max-pool 2 → dense (4·4·c3 → hidden) → ReLU → dropout → dense (→ 1) → logit

The three heads run side by side in one graph as *grouped* convolutions (``groups=3``): the weights
are block-diagonal, so no parameter, activation or gradient is shared — they are three independent
one-versus-all classifiers exactly as in the paper, batched so one ONNX call scores all three.
The first convolution reads the same single input channel into three disjoint filter banks.

Ensemble
--------
With ``members = M > 1`` the graph holds M such three-head networks, each trained on its own with
its own seed (initialisation, batch order, augmentation) and then merged, again as grouped convolutions
(groups = 3M); each head's probability is the mean of its M members' (a deep ensemble: the spread
between training seeds averages out, and on objects unlike the training ones the members disagree,
so the mean is less over-confident than any one of them). Each of the three heads is still an
independent one-versus-all classifier — now an average of M of them.
"""

from __future__ import annotations

from typing import Any, Mapping

from ..taxonomy import GRASPS

__all__ = ["DEFAULT_ARCH", "build_network", "merge_members", "network_from_state", "onnx_graph", "export_onnx"]

#: Channel widths of one head (c1, c2, c3), its hidden dense width, and the ensemble members per head (3: chosen by
#: leave-classes-out validation, docs/grasp.md).
DEFAULT_ARCH: Mapping[str, Any] = {"channels": (8, 16, 32), "hidden": 32, "dropout": 0.3, "size": 64, "batchnorm": True, "members": 3}


def build_network(
    channels: tuple[int, int, int] = (8, 16, 32),
    hidden: int = 32,
    dropout: float = 0.3,
    size: int = 64,
    batchnorm: bool = True,
    members: int = 1,
):
    """A fresh (randomly initialised, torch-seeded) three-head grasp network.

    Parameters
    ----------
    channels : (int, int, int)
        Convolution widths of *one* head.
    hidden : int
        Width of one head's hidden dense layer.
    dropout : float
        Dropout before each head's output layer (training only).
    size : int
        Input side; must be divisible by 16.
    batchnorm : bool
        Batch normalisation after each convolution (per channel, so per head; folded into the
        convolutions in the ONNX graph).
    members : int
        Ensemble members (see the module docstring); 1 = a single three-head network.

    Returns
    -------
    torch.nn.Module
        ``forward(x)`` takes ``(n, 1, size, size)`` float32 (or ``(n, members, size, size)``, one frame
        per member) and returns ``(n, 3 · members)``
        logits, member-major, each member's columns in :data:`~dvsgrasp.grasp.GRASPS` order;
        ``.probabilities(x)`` returns ``(n, 3)``: the sigmoid, averaged over the members.

    Raises
    ------
    ValueError
        ``size`` is not a positive multiple of 16, or ``members < 1``.
    """
    import torch
    from torch import nn

    if size <= 0 or size % 16:
        raise ValueError(f"input size must be a positive multiple of 16, got {size}")
    m = int(members)
    if m < 1:
        raise ValueError(f"members must be at least 1, got {members}")
    h = len(GRASPS) * m  # one group per head of every member
    c1, c2, c3 = (int(c) for c in channels)
    final = size // 16

    from collections import OrderedDict

    def block(i: int, cin: int, cout: int, k: int, stride: int, groups: int) -> list:
        layers = [(f"conv{i}", nn.Conv2d(cin, cout, k, stride=stride, padding=k // 2, groups=groups))]
        if batchnorm:
            layers.append((f"bn{i}", nn.BatchNorm2d(cout)))
        return layers + [(f"relu{i}", nn.ReLU()), (f"pool{i}", nn.MaxPool2d(2))]

    class GraspNet(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.features = nn.Sequential(
                OrderedDict(
                    block(1, m, h * c1, 5, 2, m) + block(2, h * c1, h * c2, 3, 1, h) + block(3, h * c2, h * c3, 3, 1, h)
                )
            )
            # Dense layers as grouped convolutions: a final×final kernel over the final×final map is a
            # dense layer per head; 1×1 grouped is the per-head output unit.
            self.classifier = nn.Sequential(
                OrderedDict(
                    [
                        ("fc", nn.Conv2d(h * c3, h * hidden, final, groups=h)),
                        ("relu", nn.ReLU()),
                        ("dropout", nn.Dropout(dropout)),
                        ("out", nn.Conv2d(h * hidden, h, 1, groups=h)),
                    ]
                )
            )

        members = m

        def forward(self, x: torch.Tensor) -> torch.Tensor:
            if x.shape[1] == 1 and m > 1:  # at run time every member reads the same frame
                x = x.expand(-1, m, -1, -1)
            return self.classifier(self.features(x)).flatten(1)

        def probabilities(self, x: torch.Tensor) -> torch.Tensor:
            p = torch.sigmoid(self.forward(x).double())  # float64, as the ONNX graph (no ties at 1.0)
            return p.view(len(p), m, len(GRASPS)).mean(1)

    return GraspNet()


def merge_members(nets: list, arch: Mapping[str, Any]):
    """One ``members = len(nets)`` network holding the one-member networks ``nets`` side by side.

    Every parameter and batch-norm statistic is concatenated along its output channels, member after
    member, which is the channel order of :func:`build_network` with ``members``: member k's heads are
    groups 3k..3k+2 of every layer, and its first convolution reads input channel k (at run time, the
    same frame for all).
    """
    import torch

    states = [n.state_dict() for n in nets]
    merged = {}
    for key, v in states[0].items():
        merged[key] = v if v.ndim == 0 else torch.cat([s[key] for s in states], dim=0)
    return network_from_state(merged, {**arch, "members": len(nets)})


def network_from_state(state: Mapping[str, Any], arch: Mapping[str, Any]):
    """Rebuild a network from ``arch`` (as in :data:`DEFAULT_ARCH`) and load ``state`` (a ``state_dict``)."""
    net = build_network(
        tuple(arch["channels"]), int(arch["hidden"]), float(arch["dropout"]), int(arch["size"]),
        bool(arch.get("batchnorm", False)), int(arch.get("members", 1)),
    )
    net.load_state_dict(state)
    net.eval()
    return net


def onnx_graph(state: Mapping[str, Any], size: int = 64, opset: int = 17):
    """The network of ``state`` (a ``state_dict`` of :func:`build_network`) as an ONNX model, sigmoid included.

    Built node by node with :mod:`onnx.helper` from the weights (numpy), not through torch's exporter:
    the graph is a few standard operators (Conv, Relu, MaxPool, Flatten, Cast, Sigmoid) that any onnxruntime
    runs, and the export does not depend on which torch exporter a given torch version ships.
    Input ``input`` (n, 1, size, size) float32 → output ``probabilities`` (n, 3). An ensemble's
    members (their number read off the output layer) all read the one input channel — the first
    convolution's filter banks side by side — and their sigmoids are averaged (Reshape, ReduceMean).
    """
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    import numpy as np

    def arr(key: str) -> np.ndarray:
        v = state[key]
        v = v.detach().cpu().numpy() if hasattr(v, "detach") else np.asarray(v)
        return np.ascontiguousarray(v, dtype=np.float32)

    h = int(arr("classifier.out.weight").shape[0])  # heads of all members
    members = h // len(GRASPS)
    inits = []
    nodes = []
    convs = [  # (state prefix, batch-norm prefix, stride, pad, group, relu, pool)
        ("features.conv1", "features.bn1", 2, 2, 1, True, True),
        ("features.conv2", "features.bn2", 1, 1, h, True, True),
        ("features.conv3", "features.bn3", 1, 1, h, True, True),
        ("classifier.fc", None, 1, 0, h, True, False),
        ("classifier.out", None, 1, 0, h, False, False),
    ]
    x = "input"
    for i, (key, bn, stride, pad, group, relu, pool) in enumerate(convs):
        w, b = arr(f"{key}.weight"), arr(f"{key}.bias")
        if bn is not None and f"{bn}.running_mean" in state:
            # fold the (eval-mode) batch norm into the convolution: y = γ (conv − μ) / √(σ² + ε) + β
            g = arr(f"{bn}.weight") / np.sqrt(arr(f"{bn}.running_var") + 1e-5)
            w = (w.astype(np.float64) * g[:, None, None, None]).astype(np.float32)
            b = ((b.astype(np.float64) - arr(f"{bn}.running_mean")) * g + arr(f"{bn}.bias")).astype(np.float32)
        inits += [numpy_helper.from_array(w, f"{key}.weight"), numpy_helper.from_array(b, f"{key}.bias")]
        y = f"conv{i}"
        nodes.append(
            helper.make_node(
                "Conv", [x, f"{key}.weight", f"{key}.bias"], [y], kernel_shape=list(w.shape[2:]),
                strides=[stride, stride], pads=[pad] * 4, group=group,
            )
        )
        x = y
        if relu:
            nodes.append(helper.make_node("Relu", [x], [f"relu{i}"]))
            x = f"relu{i}"
        if pool:
            nodes.append(helper.make_node("MaxPool", [x], [f"pool{i}"], kernel_shape=[2, 2], strides=[2, 2]))
            x = f"pool{i}"
    nodes.append(helper.make_node("Flatten", [x], ["logits"], axis=1))
    # The sigmoid runs in float64: in float32 it is exactly 1.0 for every logit above ~17, so two confident
    # heads would tie and the arg-max would fall to the first head (power) by position alone.
    nodes.append(helper.make_node("Cast", ["logits"], ["logits64"], to=TensorProto.DOUBLE))
    if members == 1:
        nodes.append(helper.make_node("Sigmoid", ["logits64"], ["probabilities"]))
    else:
        inits.append(numpy_helper.from_array(np.array([0, members, len(GRASPS)], dtype=np.int64), "member_shape"))
        nodes += [
            helper.make_node("Sigmoid", ["logits64"], ["member_probabilities"]),
            helper.make_node("Reshape", ["member_probabilities", "member_shape"], ["by_member"]),
            helper.make_node("ReduceMean", ["by_member"], ["probabilities"], axes=[1], keepdims=0),
        ]
    graph = helper.make_graph(
        nodes,
        "dvsgrasp_cnn3",
        [helper.make_tensor_value_info("input", TensorProto.FLOAT, ["n", 1, size, size])],
        [helper.make_tensor_value_info("probabilities", TensorProto.DOUBLE, ["n", len(GRASPS)])],
        initializer=inits,
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)], producer_name="dvsgrasp")
    model.doc_string = "three one-vs-all grasp heads (power, pinch, tripod) as grouped convolutions" + (
        f", each the mean of {members} ensemble members" if members > 1 else ""
    )
    onnx.checker.check_model(model)
    return model


def export_onnx(net, path: str, size: int = 64) -> None:
    """Write ``net`` as an ONNX file: input ``input`` (n, 1, size, size) float32 → ``probabilities`` (n, 3).

    The sigmoid is part of the graph, so the run-time needs nothing but onnxruntime.
    """
    import onnx

    onnx.save(onnx_graph(net.state_dict(), size), str(path))
