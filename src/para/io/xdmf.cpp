#include "para/io/xdmf.hpp"

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace para {

namespace {

/// Shortest text that reads back as the same double ("0.1", not "0.10000000000000001").
std::string real_text(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

/// Escapes the five XML special characters (file names may hold '&').
std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A plain HDF data item naming the whole dataset `path` of dimensions `dims`.
void hdf_item(std::ostream& o, const std::string& indent, const std::string& h5, const std::string& path,
              const std::string& dims, bool integer) {
  o << indent << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << (integer ? "Int" : "Float")
    << "\" Precision=\"" << (integer ? 4 : 8) << "\" Format=\"HDF\">" << h5 << ":" << path << "</DataItem>\n";
}

}  // namespace

std::string xdmf_document(const XdmfLayout& layout, const std::vector<double>& times) {
  const std::string h5 = xml_escape(layout.h5_name);
  const long k = static_cast<long>(times.size());
  const long n = layout.n_nodes;
  std::ostringstream o;
  o << "<?xml version=\"1.0\" ?>\n"
    << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
    << "  <Domain>\n"
    << "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const std::string nodes3 = std::to_string(n) + " 3";
  for (long i = 0; i < k; ++i) {
    const std::string in = "        ", group = "/xdmf/" + std::to_string(i) + "/";
    o << "      <Grid Name=\"snapshot " << i << "\" GridType=\"Uniform\">\n"
      << in << "<Time Value=\"" << real_text(times[static_cast<std::size_t>(i)]) << "\"/>\n"
      << in << "<Topology TopologyType=\"Mixed\" NumberOfElements=\"" << layout.n_cells << "\">\n";
    hdf_item(o, in + "  ", h5, "/mesh/topology", std::to_string(layout.topology_size), true);
    o << in << "</Topology>\n" << in << "<Geometry GeometryType=\"XYZ\">\n";
    hdf_item(o, in + "  ", h5, group + "x", nodes3, false);
    o << in << "</Geometry>\n";
    for (const char* name : {"u", "v"}) {
      o << in << "<Attribute Name=\"" << name << "\" AttributeType=\"Vector\" Center=\"Node\">\n";
      hdf_item(o, in + "  ", h5, group + name, nodes3, false);
      o << in << "</Attribute>\n";
    }
    o << in << "<Attribute Name=\"cell_kind\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
    hdf_item(o, in + "  ", h5, "/mesh/cell_kind", std::to_string(layout.n_cells), true);
    o << in << "</Attribute>\n";
    for (const auto& f : layout.cell_fields) {
      o << in << "<Attribute Name=\"" << xml_escape(f.name) << "\" AttributeType=\""
        << (f.vector ? "Vector" : "Scalar") << "\" Center=\"Cell\">\n";
      hdf_item(o, in + "  ", h5, group + f.name, std::to_string(layout.n_cells) + (f.vector ? " 3" : ""),
               f.integer);
      o << in << "</Attribute>\n";
    }
    o << "      </Grid>\n";
  }
  o << "    </Grid>\n"
    << "  </Domain>\n"
    << "</Xdmf>\n";
  return o.str();
}

void write_xdmf(const std::filesystem::path& path, const XdmfLayout& layout,
                const std::vector<double>& times) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::error_code ec;
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write the XDMF sidecar '" + tmp.string() + "'");
    f << xdmf_document(layout, times);
    f.flush();
    if (!f) {
      f.close();
      std::filesystem::remove(tmp, ec);  // no partial document left behind (a full disk)
      throw std::runtime_error("cannot write the XDMF sidecar '" + tmp.string() + "'");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() +
                             "': " + ec.message());
}

}  // namespace para
