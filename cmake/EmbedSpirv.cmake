# cmake -DSPV=in.spv -DHDR=out.h -DIDENT=name -P EmbedSpirv.cmake
# Writes the SPIR-V words of SPV as a constexpr uint32_t array named ${IDENT}_spv.
file(READ ${SPV} hex HEX)
string(LENGTH "${hex}" n)
math(EXPR rem "${n} % 8")
if(NOT rem EQUAL 0 OR n EQUAL 0)
  message(FATAL_ERROR "${SPV}: not a whole number of 32-bit words")
endif()
# SPIR-V on disk is little-endian: reorder each group of 4 bytes into one 0x........ word.
string(REGEX REPLACE "(..)(..)(..)(..)" "0x\\4\\3\\2\\1u," words "${hex}")
string(REGEX REPLACE "((0x........u,){8})" "\\1\n  " words "${words}")
file(WRITE ${HDR}.tmp "// Generated from ${SPV}. Do not edit.\n#pragma once\n#include <cstdint>\n"
     "inline constexpr std::uint32_t ${IDENT}_spv[] = {\n  ${words}\n};\n")
file(RENAME ${HDR}.tmp ${HDR})
