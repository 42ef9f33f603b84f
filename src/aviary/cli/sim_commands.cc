// `aviary simulate`: the simulated aviary (src/aviary/sim, docs/sim.md).
#include <spdlog/spdlog.h>

#include "aviary/cli/command.h"
#include "aviary/sim/simulate.h"
#include "aviary/util/error.h"

namespace aviary::cli {
namespace {

class Simulate : public Command {
 public:
  void Register(OptionRegistry& r) override {
    SimulateOptions& o = options_;
    r.Required(r.Add("out", &o.out, "dataset directory to write (must not exist, or be empty)"));
    r.Add("seed", &o.seed, "random seed: the same seed gives the same session, byte for byte");
    r.Add("duration", &o.duration_s, "session length, seconds");
    r.Add("width", &o.width, "render width, pixels (the intrinsics scale with it)");
    r.Add("height", &o.height, "render height, pixels");
    r.Add("hfov", &o.horizontal_fov_deg, "cameras' horizontal field of view, degrees");
    r.Add("fps", &o.fps, "frame rate, Hz");
    r.Add("birds", &o.birds, "number of birds (1..30)");
    r.Add("males", &o.males, "how many of them are male (-1: 40%, the paper's 6 of 15)");
    r.Add("no_render", &o.no_render, "truth and dataset only, no videos (statistics, social analysis)");
    r.Add("codec", &o.codec, "video codec: ffv1 (lossless) or h264 (lossy, realistic)");
    r.Add("threads", &o.threads, "rendering threads (0: all cores)");
    r.Add("trajectories", &o.trajectories,
          "CSV of external trajectories (id,t,x,y,z) driving the birds instead of the behaviour "
          "model");
    r.Add("fit_volume", &o.external.fit_volume,
          "scale and shift the external trajectories to fill the aviary");
    r.Add("external.margin_m", &o.external.margin_m, "margin kept free by --fit-volume (m)");
    r.Add("external.max_gap_s", &o.external.max_gap_s,
          "an external bird is absent across gaps in its samples longer than this (s)");

    AviaryGeometryOptions& g = o.geometry;
    r.Add("geometry.central_perches", &g.central_perches, "central perches (2 rows along x)");
    r.Add("geometry.central_drop", &g.central_drop, "central perches' distance below the ceiling (m)");
    r.Add("geometry.central_length", &g.central_length, "central perch length (m)");
    r.Add("geometry.side_perches", &g.side_perches, "side perches (half on each long wall)");
    r.Add("geometry.side_drop", &g.side_drop, "side perches' distance below the ceiling (m)");
    r.Add("geometry.side_length", &g.side_length, "side perch length (m)");
    r.Add("geometry.poles", &g.poles, "vertical poles beside every other central perch (occluders)");
    r.Add("geometry.pole_radius", &g.pole_radius, "pole radius (m)");
    r.Add("geometry.trays", &g.trays, "food and water trays on the floor");

    BehaviourOptions& b = o.behaviour;
    r.Add("behaviour.stationary_median_s", &b.stationary_median_s,
          "median drawn perching period (s), before displacements and the session's ends");
    r.Add("behaviour.stationary_p10_s", &b.stationary_p10_s, "10th percentile drawn perching period (s)");
    r.Add("behaviour.stationary_p90_s", &b.stationary_p90_s, "90th percentile drawn perching period (s)");
    r.Add("behaviour.stationary_min_s", &b.stationary_min_s, "shortest drawn perching period (s)");
    r.Add("behaviour.stationary_max_s", &b.stationary_max_s, "longest drawn perching period (s)");
    r.Add("behaviour.extra_leg_probability", &b.extra_leg_probability,
          "probability of one more flight leg in a trip (geometric number of legs)");
    r.Add("behaviour.pause_min_s", &b.pause_min_s, "shortest pause between legs of a trip (s)");
    r.Add("behaviour.pause_max_s", &b.pause_max_s, "longest pause between legs of a trip (s)");
    r.Add("behaviour.take_off_landing_s", &b.take_off_landing_s,
          "time a flight leg spends taking off and landing (s)");
    r.Add("behaviour.speed_min_mps", &b.speed_min_mps, "slowest mean flight speed of a leg (m/s)");
    r.Add("behaviour.speed_max_mps", &b.speed_max_mps, "fastest mean flight speed of a leg (m/s)");
    r.Add("behaviour.arc_height_m", &b.arc_height_m, "largest upward bulge of a flight path (m)");
    r.Add("behaviour.distance_scale_m", &b.distance_scale_m,
          "destinations are weighted by exp(-distance / this) (m)");
    r.Add("behaviour.floor_weight", &b.floor_weight, "share of destinations on the floor");
    r.Add("behaviour.wall_weight", &b.wall_weight, "share of destinations on the wall mesh");
    r.Add("behaviour.min_spacing_m", &b.min_spacing_m, "closest two birds perch (body centres, m)");
    r.Add("behaviour.bond_attraction", &b.bond_attraction,
          "weight factor of a destination near a bonded partner");
    r.Add("behaviour.partner_seek_probability", &b.partner_seek_probability,
          "share of a bonded bird's trips that go straight to its partner");
    r.Add("behaviour.male_approach_probability", &b.male_approach_probability,
          "share of a male's trips that approach another male (more for dominant males)");
    r.Add("behaviour.displacement_probability", &b.displacement_probability,
          "probability that a male leaves when a higher-ranked male lands beside him");
    r.Add("behaviour.female_leave_probability", &b.female_leave_probability,
          "probability that a female leaves when a male other than her partner lands beside her");
    r.Add("behaviour.interaction_distance_m", &b.interaction_distance_m,
          "distance within which birds interact (m)");
    r.Add("behaviour.leave_window_s", &b.leave_window_s, "a displaced bird leaves within this (s)");
    r.Add("behaviour.song_rate_near_bonded", &b.song_rate_near_bonded,
          "songs per second of a male beside his bonded female");
    r.Add("behaviour.song_rate_near_female", &b.song_rate_near_female,
          "songs per second of a male beside another female");
    r.Add("behaviour.song_rate_alone", &b.song_rate_alone, "songs per second of a male otherwise");
    r.Add("behaviour.small_move_rate", &b.small_move_rate,
          "small moves (hops, turns) per second while perched");
    r.Add("behaviour.small_move_max_m", &b.small_move_max_m, "longest hop along a perch (m, < 0.1)");
    r.Add("behaviour.warm_up_s", &b.warm_up_s, "simulated time before frame 0 (s)");

    RenderOptions& v = o.render;
    r.Add("render.textures", &v.textures, "procedural textures (gravel floor, scenery behind the mesh)");
    r.Add("render.texture_contrast", &v.texture_contrast, "scale of every texture's contrast");
    r.Add("render.wire_mesh", &v.wire_mesh, "wire mesh of the walls and ceiling");
    r.Add("render.mesh_spacing_m", &v.mesh_spacing_m, "mesh spacing (m)");
    r.Add("render.mesh_wire_m", &v.mesh_wire_m, "mesh wire thickness (m)");
    r.Add("render.mesh_opacity", &v.mesh_opacity, "mesh opacity");
    r.Add("render.background_supersampling", &v.background_supersampling,
          "background samples per pixel along each axis");
    r.Add("render.sun_elevation_deg", &v.sun_elevation_deg, "sun elevation (degrees)");
    r.Add("render.sun_azimuth_deg", &v.sun_azimuth_deg, "sun azimuth at time 0 (degrees from +x)");
    r.Add("render.sun_azimuth_rate_deg_per_s", &v.sun_azimuth_rate_deg_per_s,
          "sun azimuth drift (degrees/s): shadows move faster than perched birds");
    r.Add("render.sun_elevation_wobble_deg", &v.sun_elevation_wobble_deg,
          "slow oscillation of the sun's elevation (degrees)");
    r.Add("render.sun_elevation_period_s", &v.sun_elevation_period_s, "its period (s)");
    r.Add("render.ambient", &v.ambient, "sky light, fraction of the albedo");
    r.Add("render.diffuse", &v.diffuse, "direct sun at normal incidence, fraction of the albedo");
    r.Add("render.shadows", &v.shadows, "cast shadows of birds (and structures) on floor and walls");
    r.Add("render.shadow_strength", &v.shadow_strength, "brightness removed in full shadow");
    r.Add("render.shadow_softness_px", &v.shadow_softness_px, "shadow edge blur (pixels)");
    r.Add("render.structure_shadows", &v.structure_shadows, "perches and poles cast shadows too");
    r.Add("render.illumination_drift", &v.illumination_drift, "slow global gain drift per camera");
    r.Add("render.drift_amplitude", &v.drift_amplitude, "relative gain of the slow drift");
    r.Add("render.drift_period_s", &v.drift_period_s, "period of the slow drift (s)");
    r.Add("render.flicker_amplitude", &v.flicker_amplitude, "relative gain of the faster drift");
    r.Add("render.flicker_period_s", &v.flicker_period_s, "period of the faster drift (s)");
    r.Add("render.noise", &v.noise, "Gaussian sensor noise");
    r.Add("render.noise_sigma", &v.noise_sigma, "sensor noise (grey levels)");
    r.Add("render.motion_blur", &v.motion_blur, "motion blur of moving birds");
    r.Add("render.blur_samples", &v.blur_samples, "sub-frame samples of the exposure");
    r.Add("render.shutter_fraction", &v.shutter_fraction, "exposure, fraction of the frame interval");
    r.Add("render.camouflage_females", &v.camouflage_females,
          "females' brown pulled towards the floor colour");
    r.Add("render.female_contrast", &v.female_contrast,
          "1: a distinct brown; 0: the floor's own colour");
    r.Add("render.leg_bands", &v.leg_bands, "coloured leg bands (seen from some views only)");
    r.Add("render.band_radius_m", &v.band_radius_m, "leg band radius (m)");
    r.Add("render.wings", &v.wings, "flapping wings in flight");
    r.Add("render.wingbeat_hz", &v.wingbeat_hz, "wing beats per second");
    r.Add("render.colour_jitter", &v.colour_jitter, "per-bird variation of the plumage albedo");
    r.Add("render.instance_min_coverage", &v.instance_min_coverage,
          "a blurred bird owns a pixel of the instance map above this exposure coverage");

    CalibrationNoiseOptions& n = o.calibration_noise;
    r.Add("calibration_noise.rotation_deg", &n.rotation_deg,
          "noisy calibration: rotation error per camera, standard deviation (degrees)");
    r.Add("calibration_noise.translation_m", &n.translation_m,
          "noisy calibration: camera centre error per axis, standard deviation (m)");
    r.Add("calibration_noise.focal_fraction", &n.focal_fraction,
          "noisy calibration: relative focal length error, standard deviation");
  }

  void Run(const OptionRegistry& r) override {
    const SimulateSummary s = RunSimulation(options_, r.EffectiveToml());
    fmt::print(
        "wrote {}: {} birds, {} frames; {} stationary and {} motion sequences, {} songs{}\n",
        options_.out.string(), s.birds, s.frames, s.stationary_sequences, s.motion_sequences,
        s.songs, s.rendered ? "; videos in recording/" : " (no videos: --no-render)");
  }

 private:
  SimulateOptions options_;
};

}  // namespace

std::vector<CommandSpec> SimCommands() {
  return {Spec<Simulate>("simulate",
                         "simulate an aviary session: truth, WILD dataset and (unless "
                         "--no-render) videos")};
}

}  // namespace aviary::cli
