# bake_lut.cmake - the preview's display look: ocio/config.ocio's "ACES 1.0 - SDR Video" view on
# "sRGB - Display" (umbra-tonemap's default) as a 65^3 LUT over ACEScct.
# ociobakelut converts colour space to colour space: the display space is reached through the
# config's default view transform, so a copy of the config names the ACES view there.
file(READ ${SRC} cfg)
string(REGEX REPLACE "\ndefault_view_transform:[^\n]*" "\ndefault_view_transform: ACES 1.0 - SDR Video"
       cfg "${cfg}")
get_filename_component(dir ${OUT} DIRECTORY)
file(MAKE_DIRECTORY ${dir})
file(WRITE ${dir}/bake.ocio "${cfg}")
execute_process(
  COMMAND ${BAKE} --iconfig ${dir}/bake.ocio --inputspace ACEScct --outputspace "sRGB - Display"
          --format iridas_cube --cubesize 65 ${OUT}.tmp
  RESULT_VARIABLE rc ERROR_VARIABLE msg)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ociobakelut failed (${rc}): ${msg}")
endif()
file(RENAME ${OUT}.tmp ${OUT})
