"""The FMUs' sources, installed as package data: the slave scripts (``hook_load/``,
``block_motion/``, ``pump/``) and the error shim (``fmi_shim/``).  The packages the FMUs ship,
``hookload_physics`` and ``fmu_base``, live here too but are installed as packages of their own.
``hookload build`` (``hookload.fmus.build``) finds everything through this package, in a source
checkout and in an installed wheel alike."""
