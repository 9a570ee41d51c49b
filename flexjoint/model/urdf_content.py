"""URDF content beside the kinematic tree: transmissions, and what a run does not use.

:func:`transmission_ratios` reads the gear ratio of every ``<transmission>`` as
written: a number, or the raw text when it is not one (e.g. an unexpanded xacro
``${reduction}``). The text is refused only where a drive table needs that ratio
(:func:`~flexjoint.model.drive_sidecar.entry_drive` names the joint and the fix), never
at load time: a transmission flexjoint does not use cannot stop a load.

:func:`unused_content` lists what flexjoint does not read in a given load --
``<transmission>`` elements when the drives do not come from a drive table,
``<gazebo>``, ``<ros2_control>`` and any other top-level tag it does not know --
and :func:`warn_unused` says it in one :class:`~flexjoint.exceptions.AssumptionWarning`.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from collections import Counter

from flexjoint.exceptions import AssumptionWarning

#: Top-level URDF tags flexjoint reads (``transmission`` only with a drive table).
READ_TAGS = frozenset({"link", "joint", "material"})


def transmission_ratios(root: ET.Element) -> dict[str, float | str]:
    """Gear ratio by joint from ``<transmission>`` elements (ROS 1 formats).

    Reads ``<actuator><mechanicalReduction>`` and the older form with
    ``<mechanicalReduction>`` directly under ``<transmission>``. A value that is not
    a number is kept as its text (refused only if a drive table uses it).
    (yourdfpy 0.0.56 does not parse transmissions at all, so this is done here.)
    """
    ratios: dict[str, float | str] = {}
    for tr in root.findall("transmission"):
        node = tr.find("actuator/mechanicalReduction")
        if node is None:
            node = tr.find("mechanicalReduction")
        text = (node.text or "").strip() if node is not None else ""
        if not text:
            continue
        try:
            reduction: float | str = float(text)
        except ValueError:
            reduction = f"{text} (transmission {tr.get('name')!r})"
        for joint in tr.findall("joint"):
            if joint.get("name"):
                ratios[str(joint.get("name"))] = reduction
    return ratios


def unused_content(root: ET.Element, drives_from_table: bool) -> list[str]:
    """What of the URDF this load does not use, one phrase per kind of element.

    Parameters
    ----------
    root
        The ``<robot>`` element.
    drives_from_table
        Whether the drives come from a drive table (which may read the
        transmissions' gear ratios); otherwise transmissions are unused.
    """
    counts = Counter(child.tag for child in root if isinstance(child.tag, str))
    phrases = []
    for tag, count in sorted(counts.items()):
        if tag in READ_TAGS or (tag == "transmission" and drives_from_table):
            continue
        what = f"{count} <{tag}> element{'s' if count > 1 else ''}"
        if tag == "transmission":
            names = [str(t.get("name")) for t in root.findall("transmission")]
            what += f" ({', '.join(names)}; the drives do not come from a drive table)"
        phrases.append(what)
    return phrases


def warn_unused(where: str, phrases: list[str]) -> None:
    """One :class:`AssumptionWarning` naming the unused content (nothing if there is none)."""
    if phrases:
        warnings.warn(
            f"{where}: not used by flexjoint in this load (ignored): {'; '.join(phrases)}",
            AssumptionWarning,
            stacklevel=3,
        )


__all__ = ["READ_TAGS", "transmission_ratios", "unused_content", "warn_unused"]
