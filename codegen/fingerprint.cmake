# cmake -DOUT=FILE -DROOT=DIR -DSOURCES="a;b;…" -P fingerprint.cmake: writes FILE defining
# ISD_GENERATOR_FINGERPRINT, the SHA-256 of the generator's sources (names relative to ROOT, sorted,
# then contents), so that the emission cache never serves code of another generator.
list(SORT SOURCES)
set(all "")
foreach(f IN LISTS SOURCES)
  file(SHA256 "${f}" h)
  file(RELATIVE_PATH rel "${ROOT}" "${f}")
  string(APPEND all "${rel} ${h}\n")
endforeach()
string(SHA256 fingerprint "${all}")
set(text "// Written by codegen/fingerprint.cmake at build time: the digest of the generator's sources.\n#define ISD_GENERATOR_FINGERPRINT \"${fingerprint}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${text}")
