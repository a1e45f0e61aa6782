"""Tables II and III of the paper, their figures, and the HTML report (beside the pipeline, not in it).

- Table II (orientation): :func:`evaluate_orientation` (files + numbers), :func:`orientation_records` (every
  window of every benchmark recording under chosen window sizes and noise filters — reusable for other
  per-window evaluations), :func:`orientation_table`.
- Table III (grasp type): :func:`evaluate_grasp`.
- Real recordings as the judge (label files from ``dvsgrasp label``, label-free checks): :func:`real_results`
  computes, :func:`write_real_report` writes.
- The pipeline's abstention trade-off: :func:`evaluate_decisions`.
- The object selection against a scene benchmark's truth: :func:`selection_results` computes (mergeable over
  shards: :func:`merge_selection`), :func:`write_selection_report` writes.
- The report page: :func:`write_index` with one :class:`ReportSection` per table.

Names are imported on first use, so that importing this package stays light.
"""

from __future__ import annotations

from .._lazy import lazy_loader

_LAZY = {
    "OrientationConfig": "_orientation",
    "PAPER_TABLE_II": "_orientation",
    "orientation_records": "_orientation",
    "accuracy_by_class": "_orientation",
    "orientation_table": "_orientation",
    "evaluate_orientation": "_orientation",
    "orientation_report_section": "_orientation",
    "evaluate_grasp": "_grasp",
    "grasp_report_section": "_grasp",
    "real_results": "_real",
    "write_real_report": "_real",
    "real_report_section": "_real",
    "PAPER_TABLE_III": "_grasp",
    "evaluate_decisions": "_decisions",
    "decisions_report_section": "_decisions",
    "selection_results": "_selection",
    "merge_selection": "_selection",
    "write_selection_report": "_selection",
    "selection_report_section": "_selection",
    "ReportSection": "_report",
    "write_index": "_report",
}

__all__ = list(_LAZY)


__getattr__, __dir__ = lazy_loader(__name__, _LAZY, globals(), __all__)
