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

/// Row `row` of the k × n × 3 dataset `dataset` as an n × 3 (1 × n × 3) hyperslab item.
void hyperslab(std::ostream& o, const std::string& indent, const std::string& h5, const char* dataset,
               long row, long k, long n) {
  o << indent << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"1 " << n << " 3\" Type=\"HyperSlab\">\n"
    << indent << "  <DataItem Dimensions=\"3 3\" NumberType=\"Int\" Format=\"XML\">" << row << " 0 0 1 1 1 1 "
    << n << " 3</DataItem>\n"
    << indent << "  <DataItem Dimensions=\"" << k << ' ' << n
    << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << dataset << "</DataItem>\n"
    << indent << "</DataItem>\n";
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
  for (long i = 0; i < k; ++i) {
    const std::string in = "        ";
    o << "      <Grid Name=\"snapshot " << i << "\" GridType=\"Uniform\">\n"
      << in << "<Time Value=\"" << real_text(times[static_cast<std::size_t>(i)]) << "\"/>\n"
      << in << "<Topology TopologyType=\"Mixed\" NumberOfElements=\"" << layout.n_cells << "\">\n"
      << in << "  <DataItem Dimensions=\"" << layout.topology_size
      << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":/mesh/topology</DataItem>\n"
      << in << "</Topology>\n"
      << in << "<Geometry GeometryType=\"XYZ\">\n";
    hyperslab(o, in + "  ", h5, "/snapshots/x", i, k, n);
    o << in << "</Geometry>\n";
    for (const char* name : {"u", "v"}) {
      o << in << "<Attribute Name=\"" << name << "\" AttributeType=\"Vector\" Center=\"Node\">\n";
      hyperslab(o, in + "  ", h5, name[0] == 'u' ? "/snapshots/u" : "/snapshots/v", i, k, n);
      o << in << "</Attribute>\n";
    }
    o << in << "<Attribute Name=\"cell_kind\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << in << "  <DataItem Dimensions=\"" << layout.n_cells
      << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":/mesh/cell_kind</DataItem>\n"
      << in << "</Attribute>\n"
      << "      </Grid>\n";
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
