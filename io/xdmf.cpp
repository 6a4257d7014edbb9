#include "io/xdmf.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/errors.hpp"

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

/// A heavy data item in the HDF5 file.
void hdf_item(std::ostringstream& xml, const std::string& indent, const std::string& dimensions,
              const char* number_type, const std::string& file, const std::string& dataset) {
  xml << indent << "<DataItem Dimensions=\"" << dimensions << "\" NumberType=\"" << number_type
      << "\" Precision=\"8\" Format=\"HDF\">" << file << ":" << dataset << "</DataItem>\n";
}

/// One grid of a snapshot: topology, geometry, and row `row` of `values` as "deflection".
void grid(std::ostringstream& xml, const std::string& name, const char* topology, std::int64_t elements,
          int nodes_per_element, const std::string& connectivity, std::int64_t points,
          const std::string& geometry, const std::string& values, std::int64_t row, std::int64_t rows,
          const std::string& file) {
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
  xml << in << "  <DataItem ItemType=\"HyperSlab\" Dimensions=\"1 " << points << "\" Type=\"HyperSlab\">\n";
  xml << in << "    <DataItem Dimensions=\"3 2\" NumberType=\"Int\" Format=\"XML\">" << row << " 0 1 1 1 "
      << points << "</DataItem>\n";
  hdf_item(xml, in + "    ", std::to_string(rows) + " " + std::to_string(points), "Float", file, values);
  xml << in << "  </DataItem>\n";
  xml << in << "</Attribute>\n";
  xml << "      </Grid>\n";
}

}  // namespace

std::string xdmf_text(const XdmfSnapshots& snapshots) {
  const std::string file = xml_escaped(snapshots.hdf5_file_name);
  const auto rows = static_cast<std::int64_t>(snapshots.times.size());
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  xml << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  xml << "<!-- Written by dati: the track's deflection (m, positive downward) at every snapshot of " << file
      << ". Open in ParaView (XDMF reader); Warp By Scalar along (0, 0, -1) shows it. -->\n";
  xml << "<Xdmf Version=\"2.0\">\n";
  xml << "  <Domain>\n";
  xml << "    <Grid Name=\"track\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::int64_t row = 0; row < rows; ++row) {
    xml << "    <Grid Name=\"snapshot " << row << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    xml << "      <Time Value=\"" << shortest(snapshots.times[static_cast<std::size_t>(row)]) << "\"/>\n";
    grid(xml, "rail", "Polyline", snapshots.rail_nodes - 1, 2, "/snapshots/mesh/rail_segments",
         snapshots.rail_nodes, "/snapshots/mesh/rail_points", "/snapshots/rail", row, rows, file);
    grid(xml, "sleepers", "Polyvertex", snapshots.sleepers, 1, "/snapshots/mesh/point_vertices",
         snapshots.sleepers, "/snapshots/mesh/sleeper_points", "/snapshots/sleeper", row, rows, file);
    grid(xml, "ballast", "Polyvertex", snapshots.sleepers, 1, "/snapshots/mesh/point_vertices",
         snapshots.sleepers, "/snapshots/mesh/ballast_points", "/snapshots/ballast", row, rows, file);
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

}  // namespace dati::io
