// Parse an SDFormat file with libsdformat (Debian's libsdformat-dev), warnings and unknown elements
// counted as errors; print each error on stderr, then what the world holds on stdout, a line each:
//   world NAME
//   model NAME static=0|1 links=N
//   visual MODEL LINK NAME uri=URI transparency=T laser_retro=R
//   collision MODEL LINK NAME uri=URI
//   frame NAME x y z roll pitch yaw   (resolved in the world frame)
// Exits 1 when the parser reports any error.
#include <iostream>
#include <sdf/sdf.hh>

static std::string uri(const sdf::Geometry *geometry) {
  return geometry && geometry->MeshShape() ? geometry->MeshShape()->Uri() : "";
}

int main(int argc, char **argv) {
  if (argc != 2) {
    std::cerr << "usage: sdf_check WORLD.sdf\n";
    return 2;
  }
  sdf::ParserConfig config;
  config.SetWarningsPolicy(sdf::EnforcementPolicy::ERR);
  config.SetUnrecognizedElementsPolicy(sdf::EnforcementPolicy::ERR);
  sdf::Root root;
  sdf::Errors errors = root.Load(argv[1], config);
  for (const auto &error : errors) std::cerr << "error: " << error << "\n";
  for (uint64_t w = 0; w < root.WorldCount(); ++w) {
    const sdf::World *world = root.WorldByIndex(w);
    std::cout << "world " << world->Name() << "\n";
    for (uint64_t m = 0; m < world->ModelCount(); ++m) {
      const sdf::Model *model = world->ModelByIndex(m);
      std::cout << "model " << model->Name() << " static=" << model->Static() << " links=" << model->LinkCount() << "\n";
      for (uint64_t l = 0; l < model->LinkCount(); ++l) {
        const sdf::Link *link = model->LinkByIndex(l);
        for (uint64_t v = 0; v < link->VisualCount(); ++v) {
          const sdf::Visual *visual = link->VisualByIndex(v);
          std::cout << "visual " << model->Name() << " " << link->Name() << " " << visual->Name()
                    << " uri=" << uri(visual->Geom()) << " transparency=" << visual->Transparency()
                    << " laser_retro=" << visual->LaserRetro() << "\n";
        }
        for (uint64_t c = 0; c < link->CollisionCount(); ++c) {
          const sdf::Collision *collision = link->CollisionByIndex(c);
          std::cout << "collision " << model->Name() << " " << link->Name() << " " << collision->Name()
                    << " uri=" << uri(collision->Geom()) << "\n";
        }
      }
    }
    for (uint64_t f = 0; f < world->FrameCount(); ++f) {
      const sdf::Frame *frame = world->FrameByIndex(f);
      ignition::math::Pose3d pose;
      sdf::Errors resolved = frame->SemanticPose().Resolve(pose, "world");
      for (const auto &error : resolved) std::cerr << "error: " << error << "\n";
      errors.insert(errors.end(), resolved.begin(), resolved.end());
      std::cout << "frame " << frame->Name() << " " << pose.Pos().X() << " " << pose.Pos().Y() << " "
                << pose.Pos().Z() << " " << pose.Rot().Roll() << " " << pose.Rot().Pitch() << " "
                << pose.Rot().Yaw() << "\n";
    }
  }
  return errors.empty() ? 0 : 1;
}
