#include "io/xdmf.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/errors.hpp"
#include "io/hdf5_file.hpp"

namespace dati::io {
namespace {

/// Escapes the five XML special characters (the file name is user-chosen).
std::string xml_escaped(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    switch (c) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      case '\'':
        escaped += "&apos;";
        break;
      default:
        escaped += c;
    }
  }
  return escaped;
}

std::string shortest(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

/// A heavy data item: the whole dataset `dataset` of the HDF5 file, of the given shape.
void hdf_item(std::ostringstream& xml, const std::string& indent, const std::string& dimensions,
              const char* number_type, const std::string& file, const std::string& dataset) {
  xml << indent << "<DataItem Dimensions=\"" << dimensions << "\" NumberType=\"" << number_type
      << "\" Precision=\"8\" Format=\"HDF\">" << file << ":" << dataset << "</DataItem>\n";
}

using NodeAttributes = std::vector<std::pair<std::string, std::string>>;

/// One grid of a snapshot: topology, geometry, `values` (one double per point) as "deflection", and
/// the `more` node attributes {name, dataset}.
void grid(std::ostringstream& xml, const std::string& name, const char* topology, std::int64_t elements,
          int nodes_per_element, const std::string& connectivity, std::int64_t points,
          const std::string& geometry, const std::string& values, const std::string& file,
          const NodeAttributes& more = {}) {
  const std::string in = "        ";
  xml << "      <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n";
  xml << in << "<Topology TopologyType=\"" << topology << "\" NumberOfElements=\"" << elements
      << "\" NodesPerElement=\"" << nodes_per_element << "\">\n";
  hdf_item(xml, in + "  ", std::to_string(elements) + " " + std::to_string(nodes_per_element), "Int", file,
           connectivity);
  xml << in << "</Topology>\n";
  xml << in << "<Geometry GeometryType=\"XYZ\">\n";
  hdf_item(xml, in + "  ", std::to_string(points) + " 3", "Float", file, geometry);
  xml << in << "</Geometry>\n";
  xml << in << "<Attribute Name=\"deflection\" AttributeType=\"Scalar\" Center=\"Node\">\n";
  hdf_item(xml, in + "  ", std::to_string(points), "Float", file, values);
  xml << in << "</Attribute>\n";
  for (const auto& [attribute, dataset] : more) {
    xml << in << "<Attribute Name=\"" << xml_escaped(attribute)
        << "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    hdf_item(xml, in + "  ", std::to_string(points), "Float", file, xml_escaped(dataset));
    xml << in << "</Attribute>\n";
  }
  xml << "      </Grid>\n";
}

/// One one-dimensional virtual dataset `name` in `group`: row `row` of `source` (rows x width).
void row_view(hid_t group, const std::string& name, const std::string& source, std::int64_t row,
              std::int64_t width) {
  const std::string what = "the snapshot view " + source + "[" + std::to_string(row) + "]";
  const hsize_t view_dims[1] = {static_cast<hsize_t>(width)};
  h5::Handle view_space(H5Screate_simple(1, view_dims, nullptr), "create a dataspace for " + what);
  const hsize_t source_dims[2] = {static_cast<hsize_t>(row) + 1, static_cast<hsize_t>(width)};
  const hsize_t source_max[2] = {H5S_UNLIMITED, static_cast<hsize_t>(width)};
  h5::Handle source_space(H5Screate_simple(2, source_dims, source_max), "create a dataspace for " + what);
  const hsize_t start[2] = {static_cast<hsize_t>(row), 0};
  const hsize_t count[2] = {1, static_cast<hsize_t>(width)};
  h5::check(H5Sselect_hyperslab(source_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
            "select " + what);
  h5::Handle plist(H5Pcreate(H5P_DATASET_CREATE), "create the property list of " + what);
  h5::check(H5Pset_virtual(plist.get(), view_space.get(), ".", source.c_str(), source_space.get()),
            "map " + what);
  h5::Handle dataset(H5Dcreate2(group, name.c_str(), H5T_NATIVE_DOUBLE, view_space.get(), H5P_DEFAULT,
                                plist.get(), H5P_DEFAULT),
                     "create " + what);
}

}  // namespace

std::string xdmf_text(const XdmfSnapshots& snapshots) {
  const std::string file = xml_escaped(snapshots.hdf5_file_name);
  const auto rows = static_cast<std::int64_t>(snapshots.times.size());
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  xml << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  // The comment names no file: a "--" in a name would end it.
  xml << "<!-- Written by dati: the track's deflection (m, positive downward) at every snapshot of the "
         "HDF5 file beside this one. Open in ParaView (any of its XDMF readers); Warp By Scalar along "
         "(0, 0, -1) shows it. -->\n";
  xml << "<Xdmf Version=\"2.0\">\n";
  xml << "  <Domain>\n";
  xml << "    <Grid Name=\"track\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::int64_t row = 0; row < rows; ++row) {
    xml << "    <Grid Name=\"snapshot " << row << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    xml << "      <Time Value=\"" << shortest(snapshots.times[static_cast<std::size_t>(row)]) << "\"/>\n";
    grid(xml, "rail", "Polyline", snapshots.rail_nodes - 1, 2, "/snapshots/mesh/rail_segments",
         snapshots.rail_nodes, "/snapshots/mesh/rail_points", snapshot_row_view("rail", row), file);
    grid(xml, "sleepers", "Polyvertex", snapshots.sleepers, 1, "/snapshots/mesh/point_vertices",
         snapshots.sleepers, "/snapshots/mesh/sleeper_points", snapshot_row_view("sleeper", row), file,
         snapshots.sleeper_attributes);
    grid(xml, "ballast", "Polyvertex", snapshots.sleepers, 1, "/snapshots/mesh/point_vertices",
         snapshots.sleepers, "/snapshots/mesh/ballast_points", snapshot_row_view("ballast", row), file);
    xml << "    </Grid>\n";
  }
  xml << "    </Grid>\n";
  xml << "  </Domain>\n";
  xml << "</Xdmf>\n";
  return xml.str();
}

void write_xdmf(const std::string& path, const XdmfSnapshots& snapshots) {
  const std::string text = xdmf_text(snapshots);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError("cannot create the XDMF file " + path + ": " + std::strerror(errno));
  out << text;
  out.flush();
  if (!out) throw IoError("cannot write the XDMF file " + path + ": " + std::strerror(errno));
}

std::string xdmf_path_for(const std::string& hdf5_path) {
  std::filesystem::path path(hdf5_path);
  path.replace_extension(".xmf");
  if (path.string() == hdf5_path) return hdf5_path + ".xmf";
  return path.string();
}

std::string snapshot_row_view(const std::string& field, std::int64_t row) {
  return "/snapshots/mesh/" + field + "/" + std::to_string(row);
}

void create_snapshot_view_groups(hid_t mesh, std::int64_t rows) {
  const auto links = static_cast<unsigned>(std::clamp<std::int64_t>(rows, 0, 1 << 16));
  for (const char* field : kSnapshotFields) h5::create_group(mesh, field, false, links);
}

void create_snapshot_row_views(hid_t file, std::int64_t row, std::int64_t rail_nodes, std::int64_t sleepers) {
  for (const char* field : kSnapshotFields) {
    h5::Handle group = h5::open_group(file, std::string("/snapshots/mesh/") + field);
    row_view(group.get(), std::to_string(row), std::string("/snapshots/") + field, row,
             std::string(field) == "rail" ? rail_nodes : sleepers);
  }
}

}  // namespace dati::io
