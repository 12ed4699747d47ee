"""head_pitch: rotation of the head on the neck at the occipital condyle (eqs 4-1..4-4)."""

from .base import HEAD_PITCH
from .pitch_joint import pitch_effect

EFFECT = pitch_effect(
    "head_pitch", HEAD_PITCH, "the occipital condyle",
    "thesis eqs 4-1..4-4; GEBOD Table 5.2 (model i), S1 = 150 in·lb/deg (model ii)",
)
