#include "io/xdmf.hpp"

#include <fmt/os.h>

namespace dustagg {

void write_xdmf(const std::string& xdmf_path, const std::string& h5, std::size_t n, const std::vector<double>& times) {
  auto out = fmt::output_file(xdmf_path);
  out.print("<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n");
  out.print("  <Grid Name=\"trajectory\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  const std::size_t frames = times.size();
  for (std::size_t f = 0; f < frames; ++f) {
    out.print("   <Grid Name=\"frame{}\" GridType=\"Uniform\">\n    <Time Value=\"{:.17g}\"/>\n", f, times[f]);
    out.print("    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\"/>\n", n);
    for (const char* field : {"position", "velocity"}) {
      const bool geometry = field[0] == 'p';
      out.print(geometry ? "    <Geometry GeometryType=\"XYZ\">\n" : "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n");
      // Hyperslab: start (f, 0, 0), stride (1, 1, 1), count (1, n, 3) of the [frames, n, 3] dataset.
      out.print("     <DataItem ItemType=\"HyperSlab\" Dimensions=\"{} 3\" Type=\"HyperSlab\">\n", n);
      out.print("      <DataItem Dimensions=\"3 3\" Format=\"XML\">{} 0 0 1 1 1 1 {} 3</DataItem>\n", f, n);
      out.print("      <DataItem Dimensions=\"{} {} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/particles/all/{}/value</DataItem>\n",
                frames, n, h5, field);
      out.print("     </DataItem>\n");
      out.print(geometry ? "    </Geometry>\n" : "    </Attribute>\n");
    }
    out.print("   </Grid>\n");
  }
  out.print("  </Grid>\n </Domain>\n</Xdmf>\n");
}

}  // namespace dustagg
