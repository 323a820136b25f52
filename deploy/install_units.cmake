# Install-time step of deploy/CMakeLists.txt: copies the systemd units with the source tree's
# /usr/local paths replaced by the prefix of this install (CMAKE_INSTALL_PREFIX is the value of
# `cmake --install --prefix`, DESTDIR is honoured).
if(IS_ABSOLUTE "${BPMCAL_UNITDIR}")
  set(_dir "$ENV{DESTDIR}${BPMCAL_UNITDIR}")
else()
  set(_dir "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${BPMCAL_UNITDIR}")
endif()
function(bpmcal_install_rewritten src dir)
  file(READ "${src}" text)
  string(REPLACE "/usr/local/bin/" "${CMAKE_INSTALL_PREFIX}/${BPMCAL_BINDIR}/" text "${text}")
  string(REPLACE "/usr/local/share/doc/bpmcal" "${CMAKE_INSTALL_PREFIX}/${BPMCAL_DOCDIR}" text
                 "${text}")
  get_filename_component(name "${src}" NAME)
  message(STATUS "Installing: ${dir}/${name}")
  file(MAKE_DIRECTORY "${dir}")
  file(WRITE "${dir}/${name}" "${text}")
endfunction()
foreach(unit ${BPMCAL_UNITS})
  bpmcal_install_rewritten("${unit}" "${_dir}")
endforeach()
foreach(f ${BPMCAL_DEPLOY_REWRITE})
  bpmcal_install_rewritten("${f}" "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${BPMCAL_DEPLOYDIR}")
endforeach()
