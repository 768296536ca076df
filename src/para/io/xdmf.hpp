#pragma once
/// The XDMF 3 sidecar of a run file (RUN.xdmf next to RUN.h5): a temporal collection with one
/// unstructured grid per snapshot, so that ParaView opens the snapshots as a time series.
///   Topology  Mixed, from /mesh/topology (XDMF cell codes: 4 triangle, 5 quadrilateral,
///             2 polyline followed by its node count 2 for a cable, 1 polyvertex followed by 1
///             for a node that belongs to no element);
///   Geometry  XYZ, /xdmf/I/x of snapshot I (the current positions x0 + u);
///   Attributes  u, v (node vectors /xdmf/I/u, /xdmf/I/v), cell_kind (/mesh/cell_kind) and the
///             cell fields named in the layout (/xdmf/I/NAME, one value or vector per cell).
/// Every data item is a plain HDF item naming a whole dataset (no HyperSlab or Function items),
/// which the legacy XDMF reader, Xdmf3ReaderS/T and meshio all read. The document refers to the
/// HDF5 file by its file name only, so the pair can be moved together.
#include <filesystem>
#include <string>
#include <vector>

namespace para {

/// What the sidecar needs to know about the run file.
struct XdmfLayout {
  std::string h5_name;     ///< file name of the run file, as the sidecar refers to it
  long n_nodes = 0;        ///< rows of /mesh/x0
  long n_cells = 0;        ///< cells described by /mesh/topology (= length of /mesh/cell_kind)
  long topology_size = 0;  ///< entries of /mesh/topology
  /// Cell fields of every snapshot group (/xdmf/I/name): name, 3-vector (else scalar), integer.
  struct CellField {
    std::string name;
    bool vector = false;
    bool integer = false;
  };
  std::vector<CellField> cell_fields;
};

/// The XDMF document for snapshots at `times` (one grid per entry, in order).
std::string xdmf_document(const XdmfLayout& layout, const std::vector<double>& times);

/// Writes xdmf_document() to `path` through a temporary file renamed into place, so that a
/// reader never sees a half-written sidecar. Throws std::runtime_error naming the path.
void write_xdmf(const std::filesystem::path& path, const XdmfLayout& layout,
                const std::vector<double>& times);

}  // namespace para
