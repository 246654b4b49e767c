/* impactdem: umbrella header of the public API. */
#ifndef IMPACTDEM_H
#define IMPACTDEM_H
#include "impactdem/collide.h"
#include "impactdem/contact.h"
#include "impactdem/params.h"
#include "impactdem/status.h"
#include "impactdem/version.h"
#include "impactdem/world.h"
#endif
