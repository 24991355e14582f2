"""The case -> model layer: a case file's object, checked, made into a
:class:`~perifrac.model.Model` of parts.

:func:`build_model` is the flow geometry -> bonds -> material -> conditions. Every check that
can fail on user input happens here, before any solver runs or any file is written; the
model it returns holds no case, only the parts and the settings the solvers and outputs read.

One module per step: the particles (:mod:`~perifrac.build.lattice`), the pre-cracks
(:mod:`~perifrac.build.cracks`), the named sets (:mod:`~perifrac.build.sets`), the probes
(:mod:`~perifrac.build.probes`), the per-particle :class:`Body` (:mod:`~perifrac.build.body`),
the material blocks (:mod:`~perifrac.build.blocks`), one factory per material
(:mod:`perifrac.build.materials`), and the assembly of bonds, material and model
(:mod:`~perifrac.build.assembly`).
"""

from perifrac.build.assembly import build_model, settings
from perifrac.build.body import Body, build_body

__all__ = ["Body", "build_body", "build_model", "settings"]
