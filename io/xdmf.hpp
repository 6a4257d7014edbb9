#pragma once
// The XDMF (version 2) description of a result file's snapshots, so that ParaView animates the track:
// one temporal collection with a spatial collection per snapshot, each of three uniform grids
//   rail      a polyline through the rail nodes (/snapshots/mesh/rail_points, rail_segments)
//   sleepers  one vertex per sleeper (/snapshots/mesh/sleeper_points, point_vertices)
//   ballast   one vertex per ballast mass (/snapshots/mesh/ballast_points, point_vertices)
// with the snapshot's row of /snapshots/{rail,sleeper,ballast} as the node attribute "deflection"
// (m, positive downward) selected by an XDMF HyperSlab. The HDF5 file is referenced by its file name
// alone: the .xmf file lives beside it. The mesh places the rail at z = 0, the sleepers at
// z = -kSleeperDrawDepth and the ballast at z = -kBallastDrawDepth (display positions only, m).

#include <cstdint>
#include <string>
#include <vector>

namespace dati::io {

inline constexpr double kSleeperDrawDepth = 0.2;  ///< m, where the sleepers are drawn below the rail
inline constexpr double kBallastDrawDepth = 0.5;  ///< m, where the ballast masses are drawn

/// What the XDMF text describes.
struct XdmfSnapshots {
  std::string hdf5_file_name;  ///< as written in the references (no directory)
  std::int64_t rail_nodes = 0;
  std::int64_t sleepers = 0;
  std::vector<double> times;  ///< s, one per snapshot row, in row order
};

/// The XDMF document (UTF-8 XML, ends with a newline).
std::string xdmf_text(const XdmfSnapshots& snapshots);

/// Writes xdmf_text to `path` (truncating). Throws IoError naming the path.
void write_xdmf(const std::string& path, const XdmfSnapshots& snapshots);

/// The .xmf path beside an HDF5 path: the extension replaced by ".xmf" ("out/dati.h5" ->
/// "out/dati.xmf"); ".xmf" appended when that would be the HDF5 path itself.
std::string xdmf_path_for(const std::string& hdf5_path);

}  // namespace dati::io
