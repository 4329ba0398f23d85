/* Status and fault codes of CIB Station: enum and lookup, from proto/codes.def. */
#ifndef CIB_CODES_H
#define CIB_CODES_H

#include <stdint.h> /* int16_t */

#ifdef __cplusplus
extern "C" {
#endif

/* CIB_OK, CIB_ERR_*, CIB_FAULT_*, CIB_LINK_*: one value per line of codes.def. */
enum cib_code {
#define CIB_CODE(name, value, message) CIB_##name = value,
#include "../../codes.def"
#undef CIB_CODE
};

/* First fault code: status.faults bit k stands for code CIB_FAULT_BASE + k. */
#define CIB_FAULT_BASE 100
/* Number of fault bits that fit in status.faults. */
#define CIB_FAULT_BITS 32

/* Symbolic name of a code ("FAULT_LOST_STEPS"), or NULL if the code is not in the list. */
const char *cib_code_name(int code);
/* Human-readable message of a code, or NULL if the code is not in the list. */
const char *cib_code_message(int code);

#ifdef __cplusplus
}
#endif
#endif
