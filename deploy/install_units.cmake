# Install-time step of deploy/CMakeLists.txt: copies the systemd units with the source tree's
# /usr/local paths replaced by the prefix of this install (CMAKE_INSTALL_PREFIX is the value of
# `cmake --install --prefix`, DESTDIR is honoured).
if(IS_ABSOLUTE "${BPMCAL_UNITDIR}")
  set(_dir "$ENV{DESTDIR}${BPMCAL_UNITDIR}")
else()
  set(_dir "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${BPMCAL_UNITDIR}")
endif()
file(MAKE_DIRECTORY "${_dir}")
foreach(unit ${BPMCAL_UNITS})
  file(READ "${unit}" text)
  string(REPLACE "/usr/local/bin/" "${CMAKE_INSTALL_PREFIX}/${BPMCAL_BINDIR}/" text "${text}")
  string(REPLACE "/usr/local/share/doc/bpmcal" "${CMAKE_INSTALL_PREFIX}/${BPMCAL_DOCDIR}" text
                 "${text}")
  get_filename_component(name "${unit}" NAME)
  message(STATUS "Installing: ${_dir}/${name}")
  file(WRITE "${_dir}/${name}" "${text}")
endforeach()
