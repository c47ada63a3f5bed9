"""The synthetic characters' bones named as armatures come from elsewhere:
Mixamo (`mixamorig:LeftUpLeg`), Rigify (`DEF-thigh.L`) and game exporters
(`b_LeftHip_05`), for trying bone pairing and the add-on on rigs whose
names seqmorph's joints do not share."""
from __future__ import annotations

from ..errors import ArgumentError

__all__ = ["STYLES", "styled_bone_name"]

STYLES = ("plain", "mixamo", "rigify", "game")

_SIDES = {"l": "Left", "r": "Right"}
_MIXAMO = {"pelvis": "Hips", "spine": "Spine1", "chest": "Spine2", "neck": "Neck",
           "head": "Head", "shoulder": "{S}Arm", "elbow": "{S}ForeArm", "wrist": "{S}Hand",
           "hip": "{S}UpLeg", "knee": "{S}Leg", "ankle": "{S}Foot", "tail_1": "Tail",
           "tail_2": "Tail1"}
_RIGIFY = {"pelvis": "spine", "spine": "spine.001", "chest": "spine.002", "neck": "spine.004",
           "head": "spine.006", "shoulder": "upper_arm.{s}", "elbow": "forearm.{s}",
           "wrist": "hand.{s}", "hip": "thigh.{s}", "knee": "shin.{s}", "ankle": "foot.{s}",
           "tail_1": "tail.001", "tail_2": "tail.002"}


def styled_bone_name(joint: str, style: str) -> str:
    """The bone of a standard quadruped or biped joint (`hip_l`, `spine`)
    as an armature of `style` (one of STYLES) names it."""
    base, side = (joint[:-2], joint[-1]) if joint[-2:] in ("_l", "_r") else (joint, "")
    if style == "plain":
        return joint
    if style == "mixamo":
        return "mixamorig:" + _MIXAMO[base].format(S=_SIDES.get(side, ""))
    if style == "rigify":
        return "DEF-" + _RIGIFY[base].format(s=side.upper())
    if style == "game":  # b_<Side><Words>_<number>, numbered as exporters do
        words = "".join(w.capitalize() for w in base.split("_"))
        return f"b_{_SIDES.get(side, '')}{words}_{sorted(_MIXAMO).index(base):02d}"
    raise ArgumentError(f"style {style!r}: choose one of {', '.join(STYLES)}")
