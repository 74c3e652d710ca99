"""Real-time wrinkle maps (Christopher Oat, "Real-Time Wrinkles", SIGGRAPH 2007).

Dynamic wrinkles: ``Topology(positions, indices).weights(deformed)`` gives every vertex's signed
weight (s > 0 compress, s < 0 stretch) from the change of its triangles' areas, averaged over welded
points so UV seams do not split it. Animated wrinkles: ``composite`` blends stretch and compress
wrinkle maps onto a base normal map by masked region weights. ``load`` reads glTF characters and rig
files. Arrays are numpy arrays; float inputs are float32 (other float dtypes are a TypeError, not a
silent rounding). The docs: docs/python.md.
"""

from ._wrinkles import (  # noqa: F401
    MEASURES,
    SMOOTHING,
    Character,
    Error,
    TemporalState,
    Topology,
    composite,
    load,
    read_image,
    write_image,
)

__all__ = ["Character", "Error", "MEASURES", "SMOOTHING", "TemporalState", "Topology", "composite", "load", "read_image", "write_image"]
