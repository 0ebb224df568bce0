#pragma once
// Point clouds sampled from triangle meshes (CAD models, reconstructed scans), uniformly by area,
// deterministic by seed like every generator here.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/io/mesh_io.h>
#include <cloudcurves/sample/options.h>

namespace cloudcurves::sample {

// options.points samples uniform by area over the mesh's triangles; options.noise moves each
// along its face normal (cloud units), options.normals stores the face normals (with the
// triangles' winding: outward for a consistently oriented closed mesh). The cloud keeps the
// mesh's coordinates, shifted into a local frame (cloud.origin) when they are large, as the
// readers do. A field "face" holds each point's triangle index. Throws Error for a mesh of zero
// area or non-finite vertices.
Cloud sample_mesh(const TriangleMesh& mesh, const SampleOptions& options);

}  // namespace cloudcurves::sample
