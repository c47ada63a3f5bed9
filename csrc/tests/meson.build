foreach name : ['test_validate', 'test_mvc', 'test_cage_deform', 'test_winding', 'test_rays',
                'test_closest', 'test_components', 'test_boundary',
                'test_edge_strain', 'test_plane_cut',
                'test_untangle', 'test_timewarp', 'test_sparse', 'test_fast_atan', 'test_svd3',
                'test_feature_normals', 'test_vertex_graph', 'test_placement',
                'test_polylines', 'test_barycentric', 'test_surface_distance', 'test_fold_depths',
                'fuzz_kernels']
  exe = executable(name, name + '.c', dependencies: libseqmorph_dep)
  test(name, exe, timeout: 120)
endforeach
