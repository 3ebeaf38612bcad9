/// The evaluated equations M q'' + C q' + K q = kb x0 + cb x0' (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Matrices {
    /// Mass matrix.
    pub m: [[f64; 2usize]; 2usize],
    /// Damping matrix.
    pub c: [[f64; 2usize]; 2usize],
    /// Stiffness matrix.
    pub k: [[f64; 2usize]; 2usize],
    /// Stiffness coupling to the input.
    pub kb: [f64; 2usize],
    /// Damping coupling to the input.
    pub cb: [f64; 2usize],
    /// The input's own stiffness.
    pub kbb: f64,
    /// The input's own damping.
    pub cbb: f64,
    /// The input's own mass (the masses it carries).
    pub mbb: f64,
}
/// The matrices at a parameter set.
pub fn matrices(__p: &Params) -> Matrices {
    let m1: f64 = __p.m1;
    let m2: f64 = __p.m2;
    let k1: f64 = __p.k1;
    let c1: f64 = __p.c1;
    let k2: f64 = __p.k2;
    let c2: f64 = __p.c2;
    Matrices {
        m: {
            #[allow(unused_mut)]
            let mut __m = [[0.0f64; 2usize]; 2usize];
            __m[0usize][0usize] = m1;
            __m[1usize][1usize] = m2;
            __m
        },
        c: {
            #[allow(unused_mut)]
            let mut __m = [[0.0f64; 2usize]; 2usize];
            __m[0usize][0usize] = (c1 + c2);
            __m[0usize][1usize] = ((-1.0) * c2);
            __m[1usize][0usize] = __m[0usize][1usize];
            __m[1usize][1usize] = c2;
            __m
        },
        k: {
            #[allow(unused_mut)]
            let mut __m = [[0.0f64; 2usize]; 2usize];
            __m[0usize][0usize] = (k1 + k2);
            __m[0usize][1usize] = ((-1.0) * k2);
            __m[1usize][0usize] = __m[0usize][1usize];
            __m[1usize][1usize] = k2;
            __m
        },
        kb: [k1, -0.0],
        cb: [c1, -0.0],
        kbb: k1,
        cbb: c1,
        mbb: 0.0,
    }
}
