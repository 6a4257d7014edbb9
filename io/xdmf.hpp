#pragma once
// The XDMF description of a result file's snapshots, so that ParaView animates the track: one
// temporal collection with a spatial collection per snapshot, each of three uniform grids
//   rail      a polyline through the rail nodes (/snapshots/mesh/rail_points, rail_segments)
//   sleepers  one vertex per sleeper (/snapshots/mesh/sleeper_points, point_vertices)
//   ballast   one vertex per ballast mass (/snapshots/mesh/ballast_points, point_vertices)
// with the snapshot's row k of /snapshots/{rail,sleeper,ballast} as the node attribute "deflection"
// (m, positive downward), read from /snapshots/mesh/{rail,sleeper,ballast}/<k>: one-dimensional HDF5
// virtual datasets, each mapping one row of the snapshot dataset (no copy of the values).
// When support keys vary along the track (/track/<key>, docs/results-format.md), the sleeper grid
// of every snapshot also carries each of them as a node attribute named by the input key
// ("pad.stiffness"), read from its /track dataset: constant in time, so ParaView can colour the
// sleepers by it or threshold on it.
//
// Every DataItem is a plain HDF reference to a whole dataset with its exact shape, NumberType and
// Precision: ParaView's three readers (XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT) all accept that form,
// while the Xdmf3 readers of ParaView 5.11 skip an attribute given as a HyperSlab or Function
// DataItem ("Skipping unrecognized array type [None]": such an item has no type until it is read).
// The HDF5 file is referenced by its file name alone: the .xmf file lives beside it. The mesh
// places the rail at z = 0, the sleepers at z = -kSleeperDrawDepth and the ballast at
// z = -kBallastDrawDepth (display positions only, m).

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace dati::io {

inline constexpr double kSleeperDrawDepth = 0.2;  ///< m, where the sleepers are drawn below the rail
inline constexpr double kBallastDrawDepth = 0.5;  ///< m, where the ballast masses are drawn

/// What the XDMF text describes.
struct XdmfSnapshots {
  std::string hdf5_file_name;  ///< as written in the references (no directory): the final name
  std::int64_t rail_nodes = 0;
  std::int64_t sleepers = 0;
  std::vector<double> times;  ///< s, one per snapshot row, in row order
  /// Node attributes of the sleeper grid beside "deflection": {name, HDF5 dataset of `sleepers`
  /// doubles}, e.g. {"pad.stiffness", "/track/pad_stiffness"}.
  std::vector<std::pair<std::string, std::string>> sleeper_attributes;
};

/// The XDMF document (UTF-8 XML, ends with a newline).
std::string xdmf_text(const XdmfSnapshots& snapshots);

/// Writes xdmf_text to `path` (truncating). Throws IoError naming the path.
void write_xdmf(const std::string& path, const XdmfSnapshots& snapshots);

/// The .xmf path beside an HDF5 path: the extension replaced by ".xmf" ("out/dati.h5" ->
/// "out/dati.xmf"); ".xmf" appended when that would be the HDF5 path itself.
std::string xdmf_path_for(const std::string& hdf5_path);

/// The snapshot fields, as named under /snapshots: "rail", "sleeper", "ballast".
inline constexpr const char* kSnapshotFields[] = {"rail", "sleeper", "ballast"};

/// "/snapshots/mesh/<field>/<row>": the one-dimensional view of row `row` of /snapshots/<field>.
std::string snapshot_row_view(const std::string& field, std::int64_t row);

/// Creates the groups /snapshots/mesh/{rail,sleeper,ballast} that hold the row views (`mesh` is the
/// /snapshots/mesh group), their headers sized for `rows` views (the planned snapshots; 0 unknown):
/// the views' links stay in the group's checksummed header, and a header grown one link at a time
/// costs O(rows) per link. Throws IoError.
void create_snapshot_view_groups(hid_t mesh, std::int64_t rows);

/// Creates the three views of snapshot row `row` in `file`: /snapshots/mesh/<field>/<row>, a
/// virtual dataset of `width` doubles (rail_nodes for rail, sleepers for sleeper and ballast)
/// mapped onto row `row` of /snapshots/<field> in the same file (source file ".": the mapping
/// survives renaming or moving the file). The row need not be written yet. Throws IoError.
void create_snapshot_row_views(hid_t file, std::int64_t row, std::int64_t rail_nodes, std::int64_t sleepers);

}  // namespace dati::io
