"""The simulated multi-station shaft-to-hole alignment cell (paper section 4.3, Tables 8-9).

:meth:`AlignmentCell.paper` builds the cell (true arm with seeded D-H errors, nominal arm for
the controller, global and eye-in-hand cameras); :meth:`AlignmentCell.align` runs one coarse +
fine alignment and :meth:`AlignmentCell.repeat` the repeated-run statistics. Deviations are
rows with columns :data:`DEVIATION_COLUMNS` (degrees and millimetres, in the hole's frame).
"""

from ._rotcal import DEVIATION_COLUMNS, AlignmentCell, AlignmentRun, AlignmentStats

__all__ = ["DEVIATION_COLUMNS", "AlignmentCell", "AlignmentRun", "AlignmentStats"]
