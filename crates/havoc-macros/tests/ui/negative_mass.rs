// A model! error: negative mass.
havoc_macros::model! {
    model bad {
        param k: stiffness = 1.0e4 N/m;
        input base: x;
        mass m1 = 1 kg;
        mass m2 = -1 kg;
        link s: base -- m1 { k = k }
        link t: m1 -- m2 { k = k }
    }
}

fn main() {}
