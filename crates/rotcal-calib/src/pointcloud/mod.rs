//! Point-cloud template matching (§3.2): filters, normals, plane segmentation, FPFH,
//! SAC-IA, point-to-plane ICP, the pipeline, mesh templates and synthetic depth scenes.
//!
//! | module | what it holds |
//! |---|---|
//! | [`cloud`] | [`PointCloud`]: positions and optional normals |
//! | [`kdtree`] | a static k-d tree (nearest, k nearest, radius) |
//! | [`surface_index`] | exact nearest-sample queries on a sampled surface via near-surface cell lists |
//! | [`filters`] | voxel down-sampling, statistical outlier removal, bilateral filter along normals |
//! | [`neighbours`] | the k nearest neighbours of every point, shared by the filters and normals |
//! | [`normals`] | PCA normals over k neighbours, oriented to a viewpoint or a reference |
//! | [`occupancy`] | a dilated voxel occupancy grid for cheap hypothesis scoring |
//! | [`plane`] | seeded RANSAC plane segmentation |
//! | [`ppf`] | point-pair-feature voting (Drost et al. 2010) |
//! | [`fpfh`] | FPFH descriptors |
//! | [`matching`] | exact k-nearest descriptor matching with projected lower bounds |
//! | [`sac_ia`] | SAC-IA coarse registration with edge-length pruning; Kabsch fit |
//! | [`icp`] | point-to-plane ICP, optionally against the exact planes of a mesh |
//! | [`registration`] | the pipeline: [`Template`], [`estimate_pose`], [`Registration`] with the ambiguity warning |
//! | [`scan`] | PLY and PCD scan files: read, write, units |
//! | [`symmetry`] | the rotational symmetries of a part (discrete groups, continuous axes), found at training |
//! | [`template`] | [`Template`] training on ring or whole-sphere views, from a mesh or a model cloud; sizes from the part |
//! | [`template_file`] | saving and loading trained templates |
//! | [`visibility`] | visibility-aware scoring of a pose against a depth scan (coverage, see-through penalty) |
//! | [`mesh`] | triangle meshes: STL reader, area-weighted sampling, procedural parts |
//! | `mesh_index` | the triangles near each ICP-target sample (built on first query) and the vertex adjacency |
//! | [`scene`] | synthetic depth-camera scenes (z-buffer, clutter, noise, dropout) |
//! | [`experiments`] | the paper's Tables 2–4 on synthetic scenes: matching rate, flat and stacked positioning |

pub mod cloud;

pub mod experiments;
pub mod filters;
pub mod fpfh;
pub mod icp;
pub mod kdtree;
pub mod matching;
pub mod mesh;
mod mesh_index;
pub mod neighbours;
pub mod normals;
pub mod occupancy;
pub mod plane;
pub mod ppf;
pub mod registration;
pub mod sac_ia;
pub mod scan;
pub mod scene;
pub mod surface_index;
pub mod symmetry;
pub mod template;
pub mod template_file;
pub mod visibility;

pub use cloud::PointCloud;
pub use mesh::TriangleMesh;
pub use registration::{estimate_pose, Registration, Template};
pub use scan::{read_scan, write_scan, LengthUnit, Scan, ScanFormat};
