#pragma once
// A thin biface: the stone tool's second family (the first is make_stone_tool's handaxe). The
// same kind of solid, a tapered-ellipsoid blank minus a union of balls, so StoneTool,
// sample_stone_tool and stone_ridges serve both; only the blank and the knapping differ.
#include <cloudcurves/sample/stone_tool.h>

#include <cstdint>

namespace cloudcurves::sample {

// A thin, lens-like biface of about 98-101 x 61-62 x 12 mm (thickness / width about 0.2), tip
// towards +x, faces +z and -z. The blank is 106 x 68 x 12.5 mm with taper 0.3; its rounded margin
// is bevelled all round by margin scars from both faces, which meet in a sharp outline (edge
// angle 180 - dihedral: median about 68 degrees, 40-80 along 99% of it or more). Per face, 45% of
// `scars_per_face` are margin scars (balls 30-50 mm in radius reaching 1.5-2.5 mm into the
// outline, centres 55-65 degrees above the mid-plane, tilted +-8 degrees along the edge) and the
// rest shallow face scars (radius 30-55 mm, 0.8-1.8 mm deep, impact points at least 9 mm apart,
// over the face out to 0.85 of the blank's parameter), so that neighbouring face scars meet in
// shallow aretes (dihedral 10-30 degrees for about 95% of their length). Scars showing under
// 15 mm^2 are dropped; the outline is repaired (at most 12 margin scars) wherever a ball from
// either face is missing, so the outline is front scar against back scar all round and little
// cortex is left. With the default 60 there are 99-115 scars, 47-59 per face. As for the handaxe,
// no scar is kept that would leave less than half the blank's thickness on a central column.
// Deterministic in `seed`; about 1 s. Throws Error for scars_per_face outside 1..80.
StoneTool make_biface(std::uint64_t seed = 1, int scars_per_face = 60);

}  // namespace cloudcurves::sample
