// Workgroup argmax over 256 invocations (fps, topk): each invocation offers
// (v, i); afterwards sv[0] / si[0] hold the largest v and its index, the lowest
// index winning ties. Ends with a barrier.
var<workgroup> sv: array<f32, 256>;
var<workgroup> si: array<u32, 256>;

fn wg_argmax(lid: u32, v: f32, i: u32) {
    sv[lid] = v;
    si[lid] = i;
    workgroupBarrier();
    for (var s = 128u; s > 0u; s = s >> 1u) {
        if (lid < s) {
            let ov = sv[lid + s];
            let oi = si[lid + s];
            if (ov > sv[lid] || (ov == sv[lid] && oi < si[lid])) {
                sv[lid] = ov;
                si[lid] = oi;
            }
        }
        workgroupBarrier();
    }
}
