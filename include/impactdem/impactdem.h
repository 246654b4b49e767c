/* impactdem: umbrella header of the public API: every public header.
 *
 * By library (CMakeLists.txt, docs/extending.md): the engine (params,
 * contact, collide, types, world, bed's data functions, status, version:
 * impactdem::engine, pkg-config impactdem-engine), eq. (4.2) (model), files,
 * pictures and runs (bed's files, render, movie, prepare, impact, sweep:
 * impactdem::io) and the analysis (analyze, fit, trajectory_fit,
 * paper_protocol, paper_report, friction_report: impactdem::analysis). */
#ifndef IMPACTDEM_H
#define IMPACTDEM_H
#include "impactdem/analyze.h"
#include "impactdem/bed.h"
#include "impactdem/collide.h"
#include "impactdem/contact.h"
#include "impactdem/fit.h"
#include "impactdem/friction_report.h"
#include "impactdem/impact.h"
#include "impactdem/model.h"
#include "impactdem/movie.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/paper_report.h"
#include "impactdem/params.h"
#include "impactdem/prepare.h"
#include "impactdem/render.h"
#include "impactdem/runs.h"
#include "impactdem/status.h"
#include "impactdem/sweep.h"
#include "impactdem/trajectory_fit.h"
#include "impactdem/types.h"
#include "impactdem/version.h"
#include "impactdem/world.h"
#endif
