# sg_warnings(target): project code builds warning-free under -Wall -Wextra.
# SG_WERROR turns warnings into errors (CI sets it) so new warnings cannot land.
option(SG_WERROR "Treat warnings in project code as errors" OFF)
function(sg_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow=local -Wno-missing-field-initializers)
  if(SG_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# sg_portable(target): code that also runs on the MCU — no exceptions, no RTTI, on every build,
# so host builds catch what the MCU would refuse.
function(sg_portable target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
endfunction()
