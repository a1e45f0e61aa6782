"""Tables II and III of the paper, their figures, and the HTML report (beside the pipeline, not in it).

- Table II (orientation): :func:`evaluate_orientation` (files + numbers) = :func:`orientation_records` (computes
  every window of every benchmark recording, or of a shard of them, under chosen window sizes and noise filters;
  shards concatenate exactly) + :func:`write_orientation_report` (writes); :func:`orientation_table`.
- Table III (grasp type): :func:`evaluate_grasp` = :func:`grasp_scores` (scores the test windows, or a shard of
  them; shards merge exactly: :func:`merge_grasp_scores`) + :func:`write_grasp_report` (writes).
- Real recordings as the judge (label files from ``dvsgrasp label``, label-free checks): :func:`real_results`
  computes, :func:`write_real_report` writes.
- The pipeline's abstention trade-off: :func:`evaluate_decisions` = :func:`decision_windows` (computes; shards merge
  exactly: :func:`merge_decision_windows`) + :func:`write_decisions_report` (writes).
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
    "write_orientation_report": "_orientation",
    "orientation_report_section": "_orientation",
    "evaluate_grasp": "_grasp",
    "GraspScores": "_grasp",
    "grasp_scores": "_grasp",
    "merge_grasp_scores": "_grasp",
    "write_grasp_report": "_grasp",
    "grasp_report_section": "_grasp",
    "real_results": "_real",
    "write_real_report": "_real",
    "real_report_section": "_real",
    "PAPER_TABLE_III": "_grasp",
    "evaluate_decisions": "_decisions",
    "DecisionWindows": "_decisions",
    "decision_windows": "_decisions",
    "merge_decision_windows": "_decisions",
    "write_decisions_report": "_decisions",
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
