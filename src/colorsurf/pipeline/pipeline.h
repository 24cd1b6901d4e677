// SPDX-License-Identifier: MIT
// The pipeline module for a front, in one include: jobs (job.h), their reports (report.h) and
// `info`'s cloud summary (summary.h). Steps are in step.h; the sample scan in synth.h.
#pragma once

#include "colorsurf/pipeline/job.h"
#include "colorsurf/pipeline/report.h"
#include "colorsurf/pipeline/summary.h"
