"""Type stub of `dvsgrasp.evaluate`: the names its `__init__.py` imports lazily, for type checkers."""

from ._decisions import (
    evaluate_decisions as evaluate_decisions,
    DecisionWindows as DecisionWindows,
    decision_windows as decision_windows,
    merge_decision_windows as merge_decision_windows,
    write_decisions_report as write_decisions_report,
    decisions_report_section as decisions_report_section,
)
from ._grasp import (
    evaluate_grasp as evaluate_grasp,
    GraspScores as GraspScores,
    grasp_scores as grasp_scores,
    merge_grasp_scores as merge_grasp_scores,
    write_grasp_report as write_grasp_report,
    grasp_report_section as grasp_report_section,
    PAPER_TABLE_III as PAPER_TABLE_III,
)
from ._orientation import (
    OrientationConfig as OrientationConfig,
    PAPER_TABLE_II as PAPER_TABLE_II,
    orientation_records as orientation_records,
    accuracy_by_class as accuracy_by_class,
    orientation_table as orientation_table,
    evaluate_orientation as evaluate_orientation,
    write_orientation_report as write_orientation_report,
    orientation_report_section as orientation_report_section,
)
from ._real import (
    real_results as real_results,
    write_real_report as write_real_report,
    real_report_section as real_report_section,
)
from ._report import (
    ReportSection as ReportSection,
    write_index as write_index,
)
from ._selection import (
    selection_results as selection_results,
    merge_selection as merge_selection,
    write_selection_report as write_selection_report,
    selection_report_section as selection_report_section,
)

__all__ = ["OrientationConfig", "PAPER_TABLE_II", "orientation_records", "accuracy_by_class", "orientation_table", "evaluate_orientation", "write_orientation_report", "orientation_report_section", "evaluate_grasp", "GraspScores", "grasp_scores", "merge_grasp_scores", "write_grasp_report", "grasp_report_section", "real_results", "write_real_report", "real_report_section", "PAPER_TABLE_III", "evaluate_decisions", "DecisionWindows", "decision_windows", "merge_decision_windows", "write_decisions_report", "decisions_report_section", "selection_results", "merge_selection", "write_selection_report", "selection_report_section", "ReportSection", "write_index"]
