// The one-line text of a status or fault code, from the one list (proto/codes.def): the link's
// command results and the acquisition's errors say it the same way.
#ifndef CIB_LINK_CODE_TEXT_H
#define CIB_LINK_CODE_TEXT_H

#include <string>

namespace cib {

// "ERR_NOT_HOMED: refused: the axis is not homed"; "code 77 (not in codes.def)" for an unknown code.
std::string CodeText(int code);
// Its symbolic name alone ("FAULT_LOST_STEPS"), "?" for an unknown code (the events' "code" field).
std::string CodeName(int code);

}  // namespace cib

#endif
