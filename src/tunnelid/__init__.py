"""tunnelid: wind-tunnel and hardware-in-the-loop identification for bridge and floater engineers.

Layers (see docs/architecture.md): ``io`` reads and writes files and converts lab conventions;
``records`` holds canonical campaigns and runs; ``signal`` and ``ident`` are physics-neutral
reduction and identification; ``aero``, ``hydro`` and ``hil`` hold the physics; ``pipelines`` chain
them; ``tables`` and ``plotting`` turn results into files and figures; ``cli`` is the command line;
``synth`` is the virtual tunnel that makes raw campaigns from known physics.
"""

from tunnelid._version import __version__

__all__ = ["__version__"]
