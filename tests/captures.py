"""The real captures the BVH reader tests write out again: a walk and the ASF/AMC pair."""

from pathlib import Path

from cpgmotion import Motion, read_asf_amc, read_bvh

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
SOURCES = ("walk", "asf_amc")


def capture(source: str) -> Motion:
    """The motion of `source`, one of SOURCES (files under MOCAP)."""
    if source == "walk":
        return read_bvh(str(MOCAP / "walk" / "cmu_05_01_walk.bvh"))
    folder = MOCAP / "other" / "asf_amc"
    return read_asf_amc(str(folder / "cmu_01.asf"), str(folder / "cmu_01_01_forward_hops_turn.amc"))
