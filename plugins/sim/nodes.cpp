#include "nodes.hpp"

#include <iostream>

namespace skygraph::sim {

namespace {
// The scenario, with the drone profile a node's `profile` param names (a name or a YAML file).
Scenario scenario_with_profile(const RunInfo& run, const std::string& file, const std::string& profile) {
  if (file.empty()) throw Error("param 'scenario' is required (a file in graphs/scenarios/)");
  Scenario s = load_scenario(run.input_file(file));
  if (!profile.empty()) s.profile = load_profile(names_profile_file(profile) ? run.input_file(profile).string() : profile);
  return s;
}
// A served world keeps the wall clock: step n happens n / fps after the clock started.
void pace(std::chrono::steady_clock::time_point t0, int step, double fps) {
  std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(step / fps)));
}
}  // namespace

void AerialCamera::open(const RunInfo& run) {
  Scenario s = scenario_with_profile(run, param(kScenario), param(kProfile));
  if (s.randomize.on) {  // which scene this draw is: read with the failures, not guessed
    OutputFile o(run.output_file("scene.yaml"));
    o << describe_draws(s);
    o.close();
  }
  world_ = std::make_shared<World>(std::move(s), std::uint64_t(param(kSeed)));
  frames_ = param(kFrames) > 0 ? param(kFrames) : world_->scenario().frames;
  pictures_.emplace(world_->scenario().profile, world_->scenario().seed);
  slot_ = world_slot(param(kWorld));
  std::lock_guard lk(slot_->mu);
  slot_->world = world_;
  if (slot_->early) world_->command(*slot_->early);
  slot_->early.reset();
}

void AerialCamera::process(Context& ctx) {
  if (ctx.tick() >= frames_) return ctx.end_of_stream();
  {
    std::lock_guard lk(slot_->mu);
    const auto p = param(kPilot);
    world_->set_pilot(p == "hover" ? Pilot::hover
                      : p == "operator" ? Pilot::operator_
                      : slot_->external ? Pilot::external
                                        : Pilot::operator_);
  }
  // The world steps at the scenario's fps; the camera delivers at the profile's picture rate,
  // with its jitter, repeated and dropped pictures (frame times show it).
  PictureClock::Kind k = ctx.tick() == 0 ? pictures_->at(0) : PictureClock::none;
  if (ctx.tick() == 0 && k == PictureClock::none) k = PictureClock::fresh;
  const bool keep = param(kRepeats) == "keep";
  while (k == PictureClock::none || (k == PictureClock::repeat && !keep)) {
    if (world_->frame() + 1 >= frames_) return ctx.end_of_stream();
    world_->step();
    k = pictures_->at(world_->time_s());
  }
  if (k == PictureClock::fresh || last_.empty()) last_ = world_->render();
  ctx.emit(kFrame, Frame{last_, world_->frame(), world_->time_s()});
  ctx.emit(kState, world_->drone_state());
  ctx.emit(kTruth, world_->truth());
}

void AerialCamera::close() {
  if (!slot_) return;
  std::lock_guard lk(slot_->mu);
  if (slot_->world == world_) slot_->world.reset();
}

void SimDrone::open(const RunInfo&) {
  slot_ = world_slot(param(kWorld));
  std::lock_guard lk(slot_->mu);
  slot_->external = true;
}

void SimDrone::process(Context& ctx) {
  Command c = ctx.get(kCommand);
  std::lock_guard lk(slot_->mu);
  if (param(kAutopilot) == "velocity" && slot_->world) {
    // What a MAVLink vehicle does with the setpoint: takeoff / land / hold as actions, velocities
    // through its velocity loop (a command without velocities: hold).
    const World& w = *slot_->world;
    if (c.action == Command::Action::none && c.has_velocity)
      c = loop_.sticks(w.drone(), VelocityLoop::to_world(w.drone(), c.vx_mps, c.vy_mps), c.vz_mps, c.yaw_rate_dps, 1.0 / w.scenario().fps);
    else if (c.action == Command::Action::none)
      c = Command{}, loop_.reset();
  }
  if (slot_->world) slot_->world->command(c);
  else slot_->early = c;
}

void SimDrone::close() {
  if (!slot_) return;
  std::lock_guard lk(slot_->mu);
  slot_->external = false;
}

void SimArdrone::open(const RunInfo& run) {
  world_ = std::make_shared<World>(scenario_with_profile(run, param(kScenario), param(kProfile)), std::uint64_t(param(kSeed)));
  pictures_.emplace(world_->scenario().profile, world_->scenario().seed);
  world_->set_pilot(Pilot::external);
  frames_ = param(kFrames) > 0 ? param(kFrames) : world_->scenario().frames;
  ArdroneServerOptions o;
  o.host = param(kHost), o.at_port = param(kAtPort), o.navdata_port = param(kNavdataPort), o.video_port = param(kVideoPort);
  o.idr_interval = param(kIdrInterval), o.start_landed = param(kStartLanded);
  o.navdata_hz = world_->scenario().profile.navdata_hz;
  server_ = std::make_unique<ArdroneServer>(world_, o);
  // Clients must find the ports bound before they start (node-ar-drone sends its one
  // navdata_demo CONFIG 30 ms after connecting and never again): say when they are.
  std::cerr << "sim.ardrone: listening on " << o.host << " (AT " << o.at_port << "/udp, navdata " << o.navdata_port
            << "/udp, video " << o.video_port << "/tcp)" << std::endl;
  t0_ = std::chrono::steady_clock::now();
  started_ = !param(kWaitForClient);
}

void SimArdrone::process(Context& ctx) {
  if (step_ >= frames_) {
    server_.reset();  // the scenario is over: the drone powers off (a connected link sees it go)
    return ctx.end_of_stream();
  }
  if (!started_) {
    // A served drone's walkers wait for the client, as a person waits for the drone to be ready:
    // otherwise the time a client takes to start decides the episode. Navdata flows meanwhile.
    if (!server_->has_video_clients() && server_->at_commands() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      return;
    }
    started_ = true;
    t0_ = std::chrono::steady_clock::now();
  }
  if (param(kRealtime)) pace(t0_, step_, world_->scenario().fps);
  world_->command(server_->command());
  if (step_++ > 0) world_->step();
  // The bottom stream at the profile's picture rate: a repeat is the encoder's skip frame.
  const PictureClock::Kind k = pictures_->at(world_->time_s());
  if (k != PictureClock::none && server_->has_video_clients())
    server_->frame(k == PictureClock::fresh ? world_->render() : cv::Mat(), world_->frame(), world_->time_s());
  ctx.emit(kTruth, world_->truth());
}

void SimMavlink::open(const RunInfo& run) {
  world_ = std::make_shared<World>(scenario_with_profile(run, param(kScenario), param(kProfile)), std::uint64_t(param(kSeed)));
  pictures_.emplace(world_->scenario().profile, world_->scenario().seed);
  world_->set_pilot(Pilot::external);
  frames_ = param(kFrames) > 0 ? param(kFrames) : world_->scenario().frames;
  MavlinkVehicleOptions o;
  o.host = param(kHost), o.port = param(kPort), o.video_port = param(kVideoPort), o.autopilot = param(kAutopilot);
  o.start_landed = param(kStartLanded);
  vehicle_ = std::make_unique<MavlinkVehicle>(world_, o);
  std::cerr << "sim.mavlink: " << o.autopilot << " vehicle listening on " << o.host << ":" << o.port
            << "/udp (MAVLink v2); camera RTP/H.264 to the client's address, port " << o.video_port << "/udp" << std::endl;
  t0_ = std::chrono::steady_clock::now();
  started_ = !param(kWaitForClient);
}

void SimMavlink::process(Context& ctx) {
  if (step_ >= frames_) {
    vehicle_.reset();  // the scenario is over: the vehicle goes silent (a connected link sees it go)
    return ctx.end_of_stream();
  }
  if (!started_) {
    // The walkers wait until a client has the vehicle (OFFBOARD / GUIDED): PX4 wants a second of
    // setpoints first, which is the autopilot's rule, not the follower's lag.
    if (!vehicle_->controlled()) {
      // The camera shows the waiting world meanwhile: a client may want pictures before it flies.
      if (vehicle_->has_peer()) {
        if (waiting_.empty()) waiting_ = world_->render();
        vehicle_->frame(waiting_, 0.0);
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / world_->scenario().fps));
      return;
    }
    started_ = true;
    t0_ = std::chrono::steady_clock::now();
  }
  if (param(kRealtime)) pace(t0_, step_, world_->scenario().fps);
  world_->command(vehicle_->command(1.0 / world_->scenario().fps));
  if (step_++ > 0) world_->step();
  if (pictures_->at(world_->time_s()) == PictureClock::fresh) vehicle_->frame(world_->render(), world_->time_s());
  ctx.emit(kTruth, world_->truth());
}

}  // namespace skygraph::sim

SKYGRAPH_PLUGIN(skygraph::sim::AerialCamera, skygraph::sim::SimDrone, skygraph::sim::SimArdrone, skygraph::sim::SimMavlink)
