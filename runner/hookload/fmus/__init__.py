"""The project's FMUs: building them from fmu_src/ with pythonfmu (:mod:`.build`) or in plain C
(:mod:`.native_build`), completing their model descriptions, and their variable tables."""
