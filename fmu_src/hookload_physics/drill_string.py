"""The drill string as N lumped axial elements: pipe elements above, BHA elements below.

Thesis chapter 4 (figure 12) and Mme et al. (2012): each element is a point mass joined to
its neighbours by axial springs (eqs. 21-23, 31).  The discretisation is C (``hl_discretise``
in model.c: equal elements per section, the spring between two elements the steel between
their centres, two half elements in series, k = 1 / (L_a/(2 E A_a) + L_b/(2 E A_b)), N/m),
the code the native FMU runs too.
"""
from __future__ import annotations

import ctypes
from dataclasses import astuple, dataclass

import numpy as np

from fmu_base import ParameterError

_double_p = ctypes.POINTER(ctypes.c_double)
_ARRAYS = ("mass", "length", "od", "axial_stiffness", "top0", "spring")


class Elements(ctypes.Structure):
    """Mirror of ``hl_elements`` in model.h."""

    _fields_ = [("n", ctypes.c_int32), *((name, _double_p) for name in _ARRAYS),
                ("is_bha", ctypes.POINTER(ctypes.c_uint8))]


class SectionMirror(ctypes.Structure):
    """Mirror of ``hl_section`` in model.h (the fields of :class:`Section`, in order)."""

    _fields_ = [*((name, ctypes.c_double) for name in ("length", "od", "id", "linear_mass")),
                ("element_count", ctypes.c_int32), ("is_bha", ctypes.c_int32)]


@dataclass(frozen=True)
class DrillString:
    """Element properties, top (index 0) to bottom, at their initial position."""

    mass: np.ndarray            # kg
    length: np.ndarray          # m
    od: np.ndarray              # m, outer diameter
    axial_stiffness: np.ndarray  # EA, N
    is_bha: np.ndarray          # bool
    top0: np.ndarray            # m MD, initial top of each element
    spring_stiffness: np.ndarray  # N/m, the N-1 springs between neighbours

    @property
    def count(self) -> int:
        return self.mass.size

    @property
    def shoulder_element(self) -> int:
        """Index of the top BHA element, whose upper face is the BHA shoulder."""
        return int(np.argmax(self.is_bha))

    @classmethod
    def _empty(cls, n: int) -> "DrillString":
        return cls(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n),
                   np.zeros(max(n, 1)))

    @classmethod
    def from_sections(cls, sections: list["Section"], *, steel_density: float, youngs_modulus: float,
                      string_top_md: float) -> "DrillString":
        """The string of ``sections`` from the top down, each split into equal elements
        (``hl_discretise``); a linear mass of 0 means steel density x steel area."""
        from .model import library
        library = library()
        mirrors = (SectionMirror * len(sections))(*(SectionMirror(*astuple(s)) for s in sections))
        n = library.hl_section_elements(mirrors, len(sections))
        if n < 1:
            raise ParameterError(f"the string's sections have {n if n >= 0 else 'a negative number of'} elements; "
                                 "accepted: sections of element_count >= 0, at least one element in all")
        string = cls._empty(n)
        library.hl_discretise(mirrors, len(sections), steel_density, youngs_modulus, string_top_md,
                              ctypes.byref(string.elements()))
        return cls.copy_of(string.elements())

    @classmethod
    def copy_of(cls, elements: Elements) -> "DrillString":
        """A copy of the C model's elements."""
        n = elements.n
        arrays = {name: np.ctypeslib.as_array(getattr(elements, name), (max(n, 1),))[:n].copy() for name in _ARRAYS}
        arrays["spring"] = arrays["spring"][:n - 1]
        is_bha = np.ctypeslib.as_array(elements.is_bha, (n,)).astype(bool)
        return cls(arrays["mass"], arrays["length"], arrays["od"], arrays["axial_stiffness"], is_bha, arrays["top0"],
                   arrays["spring"])

    def elements(self) -> Elements:
        """The C view of these arrays (valid while this string lives)."""
        arrays = [self.mass, self.length, self.od, self.axial_stiffness, self.top0, self.spring_stiffness]
        if not all(a.flags.c_contiguous and a.dtype == np.float64 for a in arrays) or self.is_bha.dtype != bool:
            raise TypeError("DrillString: accepted contiguous float64 arrays and a bool is_bha")
        return Elements(self.count, *(a.ctypes.data_as(_double_p) for a in arrays),
                        self.is_bha.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)))


@dataclass(frozen=True)
class Section:
    """A tubular section of the string: length (m), outer and inner diameter (m), linear mass
    (kg/m; 0 for steel density x steel area), how many elements it is split into, and whether it
    belongs to the BHA (friction coefficients of the BHA, its top face the shoulder)."""

    length: float
    od: float
    id: float
    linear_mass: float
    element_count: int
    is_bha: bool
