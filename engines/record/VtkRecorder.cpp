#include "VtkRecorder.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace fs = std::filesystem;

namespace mesolith {

void VtkRecorder::declare(Declaration<VtkRecorder>& d) {
    d.summary("VTK XML frames (particles, links) and a .pvd collection for ParaView")
        .role(Role::Output)
        .readsLinkOutputs()
        .doc("Writes VTK XML PolyData frames through the VTK library, for ParaView: "
             "<directory>/<name>_particles_<n>.vtp (points with id (the stable body id), radius, mass, velocity, theta, omega, "
             "force, torque) and <directory>/<name>_links_<n>.vtp (the same points; one line per link whose "
             "state is in `states`, with cell arrays id (the stable link id), state (0 intact, 1 sliding, 2 locked, 3 departing), "
             "Fr, Fs, M, dr, ds, dtheta), and the collection <directory>/<name>.pvd (open this one in "
             "ParaView; part 0 particles, part 1 links). Each file is written to a temporary name and "
             "renamed, so a frame on disk is always complete.");
    d.param("directory", &VtkRecorder::directory, std::string(), "", "output folder (created if missing)");
    d.param("name", &VtkRecorder::name, std::string("scene"), "", "file name prefix");
    d.param("states", &VtkRecorder::states, std::string("ABC"), "",
            "link states to write as lines: any of A (intact), B (sliding), C (locked), D (departing)");
    d.param("compress", &VtkRecorder::compress, true, "", "zlib-compress the binary data");
}

void VtkRecorder::prepare(Scene&) {
    if (directory.empty()) throw ParameterError(std::string(kName) + ".directory is empty: give the output folder");
    if (name.empty() || name.find('/') != std::string::npos)
        throw ParameterError(std::string(kName) + ".name must be a non-empty file name without '/'");
    for (char c : states)
        if (c < 'A' || c > 'D')
            throw ParameterError(std::string(kName) + ".states = \"" + states +
                                 "\" is out of range: allowed a combination of A, B, C, D");
    std::error_code ec;
    fs::create_directories(directory, ec);
    if (ec) throw StateError(std::string(kName) + ": cannot create folder '" + directory + "': " + ec.message());
}

void VtkRecorder::action(Scene& s) {
    s.refreshLinkOutputs();
    writeFrame(s);
}

template <class W>
static void writeAtomically(W* writer, const std::string& path) {
    const std::string tmp = path + ".tmp";
    writer->SetFileName(tmp.c_str());
    if (writer->Write() != 1)
        throw StateError("record.VTK: writing '" + path + "' failed (disk full or folder not writable?)");
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw StateError("record.VTK: cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

void VtkRecorder::writeFrame(const Scene& s) {
    const auto& b = s.bodies;
    const auto& L = s.interactions;
    const vtkIdType n = vtkIdType(b.size());

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(n);
    for (vtkIdType i = 0; i < n; ++i) points->SetPoint(i, b.pos[2 * i], b.pos[2 * i + 1], 0.0);

    auto scalar = [&](const char* nm, const auto& col) {
        vtkNew<vtkDoubleArray> a;
        a->SetName(nm);
        a->SetNumberOfValues(n);
        for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, col[i]);
        return a;
    };
    auto vector = [&](const char* nm, const auto& col) {
        vtkNew<vtkDoubleArray> a;
        a->SetName(nm);
        a->SetNumberOfComponents(3);
        a->SetNumberOfTuples(n);
        for (vtkIdType i = 0; i < n; ++i) a->SetTuple3(i, col[2 * i], col[2 * i + 1], 0.0);
        return a;
    };

    vtkNew<vtkPolyData> particles;
    particles->SetPoints(points);
    vtkNew<vtkCellArray> verts;
    for (vtkIdType i = 0; i < n; ++i) verts->InsertNextCell(1, &i);
    particles->SetVerts(verts);
    vtkNew<vtkIntArray> ids;
    ids->SetName("id");
    ids->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) ids->SetValue(i, int(b.idOf(std::size_t(i))));  // stable body ids
    auto* pd = particles->GetPointData();
    pd->AddArray(ids);
    pd->AddArray(scalar("radius", b.radius));
    pd->AddArray(scalar("mass", b.mass));
    pd->AddArray(vector("velocity", b.vel));
    pd->AddArray(scalar("theta", b.theta));
    pd->AddArray(scalar("omega", b.omega));
    pd->AddArray(vector("force", b.force));
    pd->AddArray(scalar("torque", b.torque));

    bool want[4] = {false, false, false, false};
    for (char c : states) want[c - 'A'] = true;
    vtkNew<vtkPolyData> links;
    links->SetPoints(points);
    vtkNew<vtkCellArray> lines;
    vtkNew<vtkIntArray> lid;
    lid->SetName("id");
    vtkNew<vtkUnsignedCharArray> state;
    state->SetName("state");
    const char* names[6] = {"Fr", "Fs", "M", "dr", "ds", "dtheta"};
    vtkNew<vtkDoubleArray> vals[6];
    for (int c = 0; c < 6; ++c) vals[c]->SetName(names[c]);
    for (std::size_t k = 0; k < L.size(); ++k) {
        if (!want[L.state[k]]) continue;
        vtkIdType pts[2] = {L.i[k], L.j[k]};
        lines->InsertNextCell(2, pts);
        lid->InsertNextValue(int(L.idOf(k)));  // stable link id
        state->InsertNextValue(L.state[k]);
        for (int c = 0; c < 3; ++c) {
            vals[c]->InsertNextValue(L.force[3 * k + c]);
            vals[c + 3]->InsertNextValue(L.geom[3 * k + c]);
        }
    }
    links->SetLines(lines);
    auto* cd = links->GetCellData();
    cd->AddArray(lid);
    cd->AddArray(state);
    for (int c = 0; c < 6; ++c) cd->AddArray(vals[c]);

    char num[32];
    std::snprintf(num, sizeof num, "%06zu", frames_.size());
    Frame f{s.time, name + "_particles_" + num + ".vtp", name + "_links_" + num + ".vtp"};
    vtkNew<vtkXMLPolyDataWriter> w;
    w->SetDataModeToAppended();
    if (compress) w->SetCompressorTypeToZLib();
    else w->SetCompressorTypeToNone();
    w->SetInputData(particles);
    writeAtomically(w.Get(), (fs::path(directory) / f.particles).string());
    w->SetInputData(links);
    writeAtomically(w.Get(), (fs::path(directory) / f.links).string());
    frames_.push_back(f);
    writeCollection();
}

void VtkRecorder::writeCollection() const {
    std::ostringstream os;
    os.precision(17);
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
          "  <Collection>\n";
    for (auto& f : frames_) {
        os << "    <DataSet timestep=\"" << f.time << "\" part=\"0\" file=\"" << f.particles << "\"/>\n";
        os << "    <DataSet timestep=\"" << f.time << "\" part=\"1\" file=\"" << f.links << "\"/>\n";
    }
    os << "  </Collection>\n</VTKFile>\n";
    const std::string path = (fs::path(directory) / (name + ".pvd")).string(), tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << os.str();
        out.flush();
        if (!out) throw StateError("record.VTK: writing '" + path + "' failed (disk full or folder not writable?)");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw StateError("record.VTK: cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

void VtkRecorder::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    std::vector<double> times;
    std::vector<std::string> particles, links;
    for (auto& f : frames_) {
        times.push_back(f.time);
        particles.push_back(f.particles);
        links.push_back(f.links);
    }
    w.copy(pre + "times", times);
    w.texts(pre + "particles", particles);
    w.texts(pre + "links", links);
}

// The frames written before the checkpoint stay in the collection; numbering goes on from
// there (a killed run's later frames are overwritten).
void VtkRecorder::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    const auto times = c.get<double>(pre + "times");
    const auto particles = c.texts(pre + "particles"), links = c.texts(pre + "links");
    if (particles.size() != times.size() || links.size() != times.size()) c.fail(std::string(kName) + ": bad frame list");
    frames_.clear();
    for (std::size_t k = 0; k < times.size(); ++k) frames_.push_back(Frame{times[k], particles[k], links[k]});
}

MESOLITH_REGISTER_ENGINE(VtkRecorder);

}  // namespace mesolith
