/* Protocol constants shared by the firmware and the host (the message layouts are the .lcm files of proto). */
#ifndef CIB_PROTOCOL_H
#define CIB_PROTOCOL_H

/* Version of the link protocol; bump when a link type or the framing changes incompatibly. */
#define CIB_PROTOCOL_VERSION 1

/* Serial line speed used by every port (baud). */
#define CIB_LINK_BAUD 115200

#endif
