"""Built-in robot models.

``rotcal6()`` is the default arm of rotcal: the six-axis arm of the paper's Table 1 (modified
D-H), with d1 = 0.400, a1 = 0.150, a2 = 0.450, a3 = 0.035, d4 = 0.420, d6 = 0.080 m.
"""

from ._rotcal import rotcal6

__all__ = ["rotcal6"]
