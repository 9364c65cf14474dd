"""What a shared library built for another platform is, read from its bytes: ELF (Linux), PE
(Windows DLL) and Mach-O (macOS dylib, thin or universal), and the universal Mach-O written from
thin ones.

The native build cross-compiles each FMU's binary for platforms it cannot load here; reading
the file tells whether the result is what the FMU declares: a shared library of the right
format and architecture that exports the FMI functions and needs no library beyond the
platform's own.  Layouts from the formats' own definitions: the System V ABI (ELF, ``elf.h``),
Microsoft's "PE Format" (sections "Optional Header Data Directories", "The .edata Section",
"The .idata Section") and Apple's ``<mach-o/loader.h>``, ``<mach-o/nlist.h>`` and
``<mach-o/fat.h>``.  Standard library only.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path


class BinaryFormatError(ValueError):
    """The bytes are not a shared library of a format read here."""


@dataclass(frozen=True)
class Library:
    """One architecture's shared library: format ("ELF", "PE", "Mach-O"), architecture
    ("x86_64", "aarch64"), the names of the functions and data it exports, the libraries it
    needs and, for Mach-O, whether it carries a code signature (Apple silicon loads only signed
    code)."""

    format: str
    architecture: str
    exports: frozenset[str]
    needed: tuple[str, ...]
    signed: bool = False


_ELF_MACHINES = {62: "x86_64", 183: "aarch64"}
_PE_MACHINES = {0x8664: "x86_64", 0xAA64: "aarch64"}
_MACHO_CPUS = {0x01000007: "x86_64", 0x0100000C: "aarch64"}
_MACHO_MAGIC_64 = 0xFEEDFACF
_FAT_MAGIC = 0xCAFEBABE
# Each slice of a universal file starts at a multiple of its architecture's page size, 2**12
# bytes for x86_64 and 2**14 for arm64 (as lipo places them).
_FAT_ALIGNMENTS = {0x01000007: 12, 0x0100000C: 14}


def _unpack(layout: str, data: bytes, offset: int) -> tuple:
    try:
        return struct.unpack_from(layout, data, offset)
    except struct.error:
        raise BinaryFormatError(f"truncated at byte {offset}") from None


def _c_string(data: bytes, offset: int) -> str:
    end = data.find(b"\0", offset)
    if offset < 0 or end < 0:
        raise BinaryFormatError(f"no string at byte {offset}")
    return data[offset:end].decode("ascii", "replace")


def read_elf(data: bytes) -> Library:
    """A 64-bit little-endian ELF shared object: its defined global/weak default-visibility
    dynamic symbols and DT_NEEDED entries."""
    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:
        raise BinaryFormatError("not a 64-bit little-endian ELF file")
    kind, machine = _unpack("<HH", data, 16)
    if kind != 3:   # ET_DYN
        raise BinaryFormatError(f"ELF type {kind}, not a shared object (3)")
    section_offset, = _unpack("<Q", data, 0x28)
    entry_size, count = _unpack("<HH", data, 0x3A)
    sections = [_unpack("<IIQQQQIIQQ", data, section_offset + i * entry_size) for i in range(count)]
    exports, needed = set(), []
    for _, kind, _, _, offset, size, link, _, _, item_size in sections:
        strings = sections[link][4] if link < len(sections) else 0
        if kind == 11:   # SHT_DYNSYM: Elf64_Sym
            for at in range(offset + item_size, offset + size, item_size):
                name, info, other, section = _unpack("<IBBH", data, at)
                if section != 0 and info >> 4 in (1, 2) and other & 3 == 0:
                    exports.add(_c_string(data, strings + name))
        elif kind == 6:   # SHT_DYNAMIC: Elf64_Dyn
            for at in range(offset, offset + size, 16):
                tag, value = _unpack("<qQ", data, at)
                if tag == 1:   # DT_NEEDED
                    needed.append(_c_string(data, strings + value))
    return Library("ELF", _ELF_MACHINES.get(machine, f"machine {machine}"), frozenset(exports), tuple(needed))


def read_pe(data: bytes) -> Library:
    """A PE32+ DLL: the names of its export directory and the DLLs of its import directory."""
    if data[:2] != b"MZ":
        raise BinaryFormatError("not a PE file (no MZ header)")
    header, = _unpack("<I", data, 0x3C)
    if data[header:header + 4] != b"PE\0\0":
        raise BinaryFormatError("not a PE file (no PE signature)")
    machine, section_count, _, _, _, optional_size, characteristics = _unpack("<HHIIIHH", data, header + 4)
    if not characteristics & 0x2000:   # IMAGE_FILE_DLL
        raise BinaryFormatError("a PE image but not a DLL")
    optional = header + 24
    if _unpack("<H", data, optional)[0] != 0x20B:
        raise BinaryFormatError("not PE32+ (64-bit)")
    directories = [_unpack("<II", data, optional + 112 + 8 * i) for i in range(2)]   # export, import
    sections = [_unpack("<8xIIII", data, optional + optional_size + 40 * i) for i in range(section_count)]

    def offset(address: int) -> int:
        for size, virtual, raw_size, raw in sections:
            if virtual <= address < virtual + max(size, raw_size):
                return raw + address - virtual
        raise BinaryFormatError(f"address {address:#x} is in no section")

    exports, needed = set(), []
    export_address, export_size = directories[0]
    if export_size:
        names, _, name_table = _unpack("<24xIII", data, offset(export_address))   # NumberOfNames, AddressOfNames
        for i in range(names):
            exports.add(_c_string(data, offset(_unpack("<I", data, offset(name_table) + 4 * i)[0])))
    import_address, import_size = directories[1]
    at = offset(import_address) if import_size else -1
    while at >= 0:
        lookup, _, _, name, thunks = _unpack("<IIIII", data, at)
        if not (lookup or name or thunks):
            break
        needed.append(_c_string(data, offset(name)))
        at += 20
    return Library("PE", _PE_MACHINES.get(machine, f"machine {machine:#x}"), frozenset(exports), tuple(needed))


def read_macho(data: bytes) -> Library:
    """A thin 64-bit Mach-O dylib: its external defined symbols (C names, without the leading
    underscore), LC_LOAD_DYLIB libraries and whether it has LC_CODE_SIGNATURE."""
    magic, cpu, _, kind, commands, _, _, _ = _unpack("<IiiIIIII", data, 0)
    if magic != _MACHO_MAGIC_64:
        raise BinaryFormatError("not a 64-bit little-endian Mach-O file")
    if kind != 6:   # MH_DYLIB
        raise BinaryFormatError(f"Mach-O file type {kind}, not a dylib (6)")
    exports, needed, signed, at = set(), [], False, 32
    for _ in range(commands):
        command, size = _unpack("<II", data, at)
        if command == 0x2:   # LC_SYMTAB
            symbols, count, strings, _ = _unpack("<IIII", data, at + 8)
            for i in range(count):
                name, kind_bits, section, _, _ = _unpack("<IBBhQ", data, symbols + 16 * i)
                if kind_bits & 0x01 and kind_bits & 0x0E == 0x0E and section != 0:   # N_EXT, N_SECT
                    symbol = _c_string(data, strings + name)
                    exports.add(symbol[1:] if symbol.startswith("_") else symbol)
        elif command in (0xC, 0x80000018):   # LC_LOAD_DYLIB, LC_LOAD_WEAK_DYLIB
            needed.append(_c_string(data, at + _unpack("<I", data, at + 8)[0]))
        elif command == 0x1D:   # LC_CODE_SIGNATURE
            signed = True
        at += size
    return Library("Mach-O", _MACHO_CPUS.get(cpu, f"cpu {cpu:#x}"), frozenset(exports), tuple(needed), signed)


def universal_slices(data: bytes) -> list[tuple[int, int]]:
    """(offset, size) of each slice of a universal Mach-O."""
    count, = _unpack(">I", data, 4)
    return [_unpack(">8xIII", data, 8 + 20 * i)[:2] for i in range(count)]


def read_libraries(path: str | Path) -> list[Library]:
    """The shared libraries in a file: one, or one per slice of a universal Mach-O."""
    data = Path(path).read_bytes()
    if data[:4] == b"\x7fELF":
        return [read_elf(data)]
    if data[:2] == b"MZ":
        return [read_pe(data)]
    if data[:4] == _FAT_MAGIC.to_bytes(4, "big"):
        return [read_macho(data[offset:offset + size]) for offset, size in universal_slices(data)]
    return [read_macho(data)]


def write_universal(slices: list[Path], target: Path) -> None:
    """The universal ("fat") Mach-O ``target`` of the thin dylibs ``slices`` (``<mach-o/fat.h>``:
    a big-endian header, one fat_arch per slice, each slice at a multiple of its page size)."""
    parts = [Path(path).read_bytes() for path in slices]
    offset, layout = 8 + 20 * len(parts), []
    for data in parts:
        magic, cpu, subtype = _unpack("<Iii", data, 0)
        if magic != _MACHO_MAGIC_64 or cpu not in _FAT_ALIGNMENTS:
            raise BinaryFormatError("a universal Mach-O is made of thin 64-bit x86_64 and arm64 Mach-O files")
        alignment = 1 << _FAT_ALIGNMENTS[cpu]
        offset = -(-offset // alignment) * alignment
        layout.append((cpu, subtype, offset, len(data)))
        offset += len(data)
    out = bytearray(struct.pack(">II", _FAT_MAGIC, len(parts)))
    for cpu, subtype, at, size in layout:
        out += struct.pack(">iiIII", cpu, subtype, at, size, _FAT_ALIGNMENTS[cpu])
    for (_, _, at, _), data in zip(layout, parts):
        out += bytes(at - len(out)) + data
    Path(target).write_bytes(bytes(out))
