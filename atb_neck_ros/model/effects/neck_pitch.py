"""neck_pitch: rotation of the neck on the torso at C7–T1 with the ATB torque law (eqs 4-1..4-4)."""

from .base import NECK_PITCH
from .pitch_joint import pitch_effect

EFFECT = pitch_effect(
    "neck_pitch", NECK_PITCH, "C7-T1",
    "thesis eqs 4-1..4-4; GEBOD Table 5.2 (model i), S1 = 150 in·lb/deg (model ii)",
)
